molten_test(test_grid SOURCES test_vdb_io.cpp DEPS molten::grid)
