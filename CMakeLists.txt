cmake_minimum_required(VERSION 3.25)
project(molten VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MOLTEN_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MOLTEN_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(MOLTEN_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)

include(cmake/OpenVDBModulePath.cmake)

find_package(TBB REQUIRED)
find_package(OpenVDB REQUIRED)
find_package(OpenMesh REQUIRED)

include(cmake/MoltenTarget.cmake)

add_subdirectory(libs/core)
add_subdirectory(libs/grid)
add_subdirectory(libs/mesh)
add_subdirectory(libs/image)
add_subdirectory(libs/render)
add_subdirectory(apps/cli)
add_subdirectory(apps/csv2vdb)
add_subdirectory(apps/snail)
add_subdirectory(apps/voxelize)
add_subdirectory(apps/mesh)
add_subdirectory(apps/render)
add_subdirectory(apps/imgtool)

if(MOLTEN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(MOLTEN_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(MOLTEN_FUZZ)
  add_subdirectory(fuzz)
endif()
