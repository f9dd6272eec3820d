find_package(embree 3 REQUIRED)
add_executable(molten-bench-render bench_rays.cpp)
target_link_libraries(molten-bench-render PRIVATE molten::render_internals molten::cli embree
                      TBB::tbb)
molten_target_defaults(molten-bench-render)
add_executable(molten-bench-light-sampler bench_light_sampler.cpp)
target_link_libraries(molten-bench-light-sampler PRIVATE molten::render_internals
                      benchmark::benchmark embree OpenVDB::openvdb)
target_include_directories(molten-bench-light-sampler PRIVATE ${PROJECT_SOURCE_DIR}/tests/render)
molten_target_defaults(molten-bench-light-sampler)
add_executable(molten-bench-sampler bench_sampler.cpp)
target_link_libraries(molten-bench-sampler PRIVATE molten::render_internals benchmark::benchmark)
molten_target_defaults(molten-bench-sampler)
