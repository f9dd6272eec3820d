molten_test(test_render
  SOURCES test_parser.cpp test_bxdf.cpp test_render.cpp test_sampler.cpp
  DEPS molten::render_internals TBB::tbb)
molten_test(test_volume_light SOURCES test_volume_light.cpp DEPS molten::render_internals)
molten_test(test_light_sampler SOURCES test_light_sampler.cpp DEPS molten::render_internals)
add_test(NAME render_cli_split_merge
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_split_merge.sh $<TARGET_FILE:molten-render>
                 $<TARGET_FILE:molten-imgtool>)
molten_test(test_interrupt SOURCES test_interrupt.cpp DEPS molten::render molten::grid)
foreach(mode sigint sigterm kill9 twice setup protect)
  add_test(NAME render_interrupt_${mode}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_interrupt_cli.sh $<TARGET_FILE:molten-render>
                   $<TARGET_FILE:molten-imgtool> ${mode} $<TARGET_FILE:molten-voxelize>
                   ${CMAKE_SOURCE_DIR}/data/meshes/snail_10k.ply)
endforeach()
add_test(NAME render_sizes_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_sizes_cli.sh $<TARGET_FILE:molten-render>
                 $<TARGET_FILE:molten-voxelize> ${CMAKE_SOURCE_DIR}/data/meshes/snail_10k.ply)
molten_test(test_mesh_convert SOURCES test_mesh_convert.cpp
  DEPS molten::render_internals molten::mesh)
target_compile_definitions(test_mesh_convert PRIVATE MOLTEN_MESH="$<TARGET_FILE:molten-mesh>")
add_dependencies(test_mesh_convert molten-mesh)
molten_test(test_light_cache SOURCES test_light_cache.cpp DEPS molten::render_internals)
molten_test(test_shapes SOURCES test_shapes.cpp DEPS molten::render_internals)
molten_test(test_instances SOURCES test_instances.cpp DEPS molten::render_internals)
molten_test(test_materials SOURCES test_materials.cpp DEPS molten::render_internals)
molten_test(test_textures SOURCES test_textures.cpp test_spectrum.cpp DEPS molten::render_internals)
# The shared real pbrt-v4 scenes against pbrt-v4's own images (a 64-spp render, ~15 s of CPU).
molten_test(test_pbrt_v4_scenes SOURCES test_pbrt_v4_scenes.cpp DEPS molten::render molten::grid
            LABELS pbrt_v4)
molten_test(test_surface_maps SOURCES test_surface_maps.cpp DEPS molten::render_internals)
