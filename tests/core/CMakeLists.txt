molten_test(test_core SOURCES test_error.cpp test_atomic_file.cpp test_memory.cpp
  test_interrupt_signals.cpp test_json_writer.cpp DEPS molten::core)
molten_test(test_blackbody SOURCES test_blackbody.cpp DEPS molten::core)
