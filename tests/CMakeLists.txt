include(GoogleTest)

# Where tests find the shared external data (meshes and grids made by others); tests that use it
# skip with a message when it is absent, as it is in a user's fresh clone.
set(MOLTEN_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "External test data (skipped when absent)")

# molten_test(NAME SOURCES... DEPS... [LABELS...]): one GoogleTest executable, its tests
# registered in CTest (with the CTest labels given).
function(molten_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    MOLTEN_SHARED_DATA_DIR="${MOLTEN_SHARED_DATA_DIR}"
    MOLTEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  molten_target_defaults(${name})
  if(ARG_LABELS)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

add_subdirectory(core)
add_subdirectory(grid)
add_subdirectory(csv2vdb)
add_subdirectory(mesh)
add_subdirectory(image)
add_subdirectory(render)
add_subdirectory(threads)
add_subdirectory(scripts)
add_subdirectory(charts)
add_subdirectory(farm)
add_subdirectory(scenes)
add_subdirectory(fuzz)
add_subdirectory(bad_inputs)
add_subdirectory(install)
