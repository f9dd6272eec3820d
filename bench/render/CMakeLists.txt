find_package(embree 3 REQUIRED)
add_executable(molten-bench-render bench_rays.cpp)
target_link_libraries(molten-bench-render PRIVATE molten::render molten::grid molten::cli embree
                      TBB::tbb)
target_include_directories(molten-bench-render PRIVATE ${MOLTEN_RENDER_INTERNAL_DIR})
molten_target_defaults(molten-bench-render)
add_executable(molten-bench-light-sampler bench_light_sampler.cpp)
target_link_libraries(molten-bench-light-sampler PRIVATE molten::render molten::grid
                      benchmark::benchmark)
target_include_directories(molten-bench-light-sampler
                           PRIVATE ${MOLTEN_RENDER_INTERNAL_DIR} ${PROJECT_SOURCE_DIR}/tests/render)
molten_target_defaults(molten-bench-light-sampler)
add_executable(molten-bench-sampler bench_sampler.cpp)
target_link_libraries(molten-bench-sampler PRIVATE molten::render benchmark::benchmark)
target_include_directories(molten-bench-sampler PRIVATE ${MOLTEN_RENDER_INTERNAL_DIR})
molten_target_defaults(molten-bench-sampler)
