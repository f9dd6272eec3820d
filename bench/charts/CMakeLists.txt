# Helper of the chart scripts (scripts/speed_accuracy_chart.py, scripts/stability_charts.py):
# an EXR reader for numpy (the system Python has no OpenEXR module).
add_executable(molten-exr2npy exr_to_npy.cpp)
target_link_libraries(molten-exr2npy PRIVATE molten::image molten::cli)
molten_target_defaults(molten-exr2npy)

