# Helpers of the chart scripts (scripts/speed_accuracy_chart.py, scripts/stability_charts.py):
# an EXR reader for numpy and the VolumeLight per-face power total of a scene.
add_executable(molten-exr2npy exr_to_npy.cpp)
target_link_libraries(molten-exr2npy PRIVATE molten::render)
molten_target_defaults(molten-exr2npy)

add_executable(molten-volume-power volume_power.cpp)
target_link_libraries(molten-volume-power PRIVATE molten::render molten::grid)
target_include_directories(molten-volume-power PRIVATE ${MOLTEN_RENDER_INTERNAL_DIR})
molten_target_defaults(molten-volume-power)
