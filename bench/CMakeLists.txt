# Benchmarks (see docs/BENCHMARKS.md)
add_subdirectory(render)
