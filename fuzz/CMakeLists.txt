# libFuzzer targets (clang only): configure with the `fuzz` preset, run with scripts/fuzz.sh.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "MOLTEN_FUZZ needs clang (use the 'fuzz' preset)")
endif()

function(molten_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  molten_target_defaults(${name})
endfunction()

molten_fuzzer(fuzz_csv_import SOURCES fuzz_csv_import.cpp DEPS molten::grid)
molten_fuzzer(fuzz_scene_parser SOURCES fuzz_scene_parser.cpp DEPS molten::render)
molten_fuzzer(fuzz_mesh_load SOURCES fuzz_mesh_load.cpp DEPS molten::render_internals molten::mesh)
