# The renderer's multithreaded work on one thread and on four; the `tsan` preset runs these and
# test_interrupt under ThreadSanitizer (see .ci/run; suppressions for the uninstrumented Embree
# in tsan.supp).
molten_test(test_threads SOURCES test_threads.cpp DEPS molten::render molten::grid TBB::tbb)
target_include_directories(test_threads PRIVATE ${PROJECT_SOURCE_DIR}/tests/render)

# Under ThreadSanitizer only: a deliberate race between TBB tasks must be reported, or a clean
# test_threads would prove nothing (with Debian's uninstrumented libtbb TSan also reports races
# inside TBB itself, which test_threads would then fail on).
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=thread")
  add_executable(tsan_canary tsan_canary.cpp)
  target_link_libraries(tsan_canary PRIVATE TBB::tbb)
  add_dependencies(test_threads tsan_canary)
  add_test(NAME Threads.TsanReportsADeliberateRace COMMAND tsan_canary)
  set_tests_properties(Threads.TsanReportsADeliberateRace PROPERTIES
    PASS_REGULAR_EXPRESSION "WARNING: ThreadSanitizer: data race")
endif()
