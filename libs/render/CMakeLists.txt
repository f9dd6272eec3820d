find_package(embree 3 REQUIRED)

molten_library(render
  SOURCES
    src/geometry.cpp src/tokenizer.cpp src/params.cpp src/parser.cpp src/scene_setup.cpp src/scene.cpp
    src/shapes.cpp src/surface_maps.cpp src/loop_subdivision.cpp src/ply.cpp src/materials.cpp src/spectrum.cpp src/bxdf.cpp
    src/lights.cpp
    src/environment_light.cpp src/light_sampler.cpp src/light_bvh.cpp src/volume_light.cpp src/light_cache.cpp src/accel.cpp src/camera.cpp src/path_integrator.cpp src/sampler.cpp
    src/renderer.cpp src/memory_budget.cpp
  PUBLIC_DEPS molten::core molten::image
  PRIVATE_DEPS molten::grid embree TBB::tbb)
target_compile_definitions(molten_render PRIVATE MOLTEN_VERSION="${PROJECT_VERSION}")
# The internal headers (src/) with what they include, for the renderer's own tests, benchmarks
# and fuzz targets only: neither installed nor exported.
add_library(molten_render_internals INTERFACE)
add_library(molten::render_internals ALIAS molten_render_internals)
target_include_directories(molten_render_internals INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(molten_render_internals INTERFACE molten::render molten::grid)
