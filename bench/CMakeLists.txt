# Benchmarks: Google Benchmark executables and helpers for whole-process runs (scripts in bench/).
# Figures and the commands that produced them are in docs/BENCHMARKS.md.
add_subdirectory(csv2vdb)
find_package(benchmark REQUIRED)
add_subdirectory(grid)
add_subdirectory(voxelize)
add_subdirectory(render)
add_subdirectory(charts)
