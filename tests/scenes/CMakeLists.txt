# The scenes of data/scenes/ and the pipeline scripts end to end, at tiny sizes (small snail,
# coarse voxels, 48x32 pixels, 2 spp). The scripts run the tools from this build tree.
set(scene_check ${CMAKE_CURRENT_SOURCE_DIR}/check_scene.sh ${CMAKE_BINARY_DIR})

# name, crop window inside the glass (NDC x0 x1 y0 y1), the glow's channel and the least mean it
# must reach there (with its emission scaled to 0 the snail window has 0.02), then the pipeline
# and its arguments
add_test(NAME scene_snail COMMAND ${scene_check} snail "0.45 0.6 0.62 0.72" R 0.1
         mesh --triangles 2000 --pixels-per-voxel 1)
add_test(NAME scene_sphere_grid COMMAND ${scene_check} sphere-grid "0.42 0.58 0.35 0.55" R 0.1 csv)
add_test(NAME scene_area_vs_volume COMMAND ${scene_check} area-vs-volume "0.68 0.78 0.4 0.55" R 0.1
         csv --csv ${PROJECT_SOURCE_DIR}/data/scenes/uniform_4x4x4.csv --
         --dims 4 4 4 --order xyz --voxel-size 0.5 --origin -1 -1 -1 --cell-centered)
add_test(NAME scene_blue_glass COMMAND ${scene_check} blue-glass "0.45 0.6 0.68 0.78" B 0.1
         mesh --triangles 2000 --pixels-per-voxel 1 --
         --rule height --axis y --bottom-value 1 --top-value 0.3 --color 0.1 0.35 1)
add_test(NAME scene_glassblower COMMAND ${scene_check} glassblower "0.39 0.46 0.42 0.48" R 0.1
         mesh --triangles 2000 --pixels-per-voxel 1)
add_test(NAME scene_glassblower_temperature
         COMMAND ${scene_check} glassblower-temperature "0.39 0.46 0.42 0.48" R 0.1
         mesh --triangles 2000 --pixels-per-voxel 1 --
         --rule temperature --bottom-kelvin 1400 --top-kelvin 1000 --skin-drop 250)
add_test(NAME pipeline_failures
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_failures.sh ${CMAKE_BINARY_DIR})
add_test(NAME pipeline_user_files
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_user_files.sh ${CMAKE_BINARY_DIR})
add_test(NAME render_hero_small COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/hero_small.sh ${CMAKE_BINARY_DIR})
add_test(NAME chart_voxel_size_quick
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/voxel_size_chart.py --quick
                 --build ${CMAKE_BINARY_DIR} --out-dir ${CMAKE_CURRENT_BINARY_DIR}/charts)
set_tests_properties(scene_snail scene_sphere_grid scene_area_vs_volume scene_blue_glass
                     scene_glassblower scene_glassblower_temperature
                     pipeline_failures pipeline_user_files render_hero_small
                     chart_voxel_size_quick
                     PROPERTIES LABELS scenes)
