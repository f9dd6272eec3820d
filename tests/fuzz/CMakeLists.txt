# Every input that once made a fuzzer fail (fuzz/regressions/<target>/) replayed through the
# fuzz target's entry point with a plain main, so that it runs in every build and under the
# sanitizers of the `fuzz` preset. The corpora's hand-made seeds are replayed too: they reach
# the readers' success paths.
set(fuzz_dir ${PROJECT_SOURCE_DIR}/fuzz)
function(molten_fuzz_replay target)
  cmake_parse_arguments(ARG "" "" "DEPS;CORPUS" ${ARGN})
  add_executable(${target}_replay ${fuzz_dir}/${target}.cpp ${fuzz_dir}/replay_main.cpp)
  target_link_libraries(${target}_replay PRIVATE ${ARG_DEPS})
  molten_target_defaults(${target}_replay)
  add_test(NAME fuzz_regressions.${target}
           COMMAND ${target}_replay ${fuzz_dir}/regressions/${ARG_CORPUS}
                   ${fuzz_dir}/corpus/${ARG_CORPUS})
endfunction()

molten_fuzz_replay(fuzz_csv_import DEPS molten::grid CORPUS csv)
molten_fuzz_replay(fuzz_scene_parser DEPS molten::render CORPUS scene)
molten_fuzz_replay(fuzz_mesh_load DEPS molten::render_internals molten::mesh CORPUS mesh)
