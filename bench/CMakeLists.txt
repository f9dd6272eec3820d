# Benchmarks (see docs/BENCHMARKS.md)
find_package(benchmark REQUIRED)
add_subdirectory(grid)
add_subdirectory(voxelize)
