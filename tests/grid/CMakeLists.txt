molten_test(test_grid SOURCES test_vdb_io.cpp DEPS molten::grid)
molten_test(test_emission_field SOURCES test_emission_field.cpp DEPS molten::grid)
