molten_test(test_csv2vdb SOURCES test_csv2vdb.cpp DEPS molten::grid)
target_compile_definitions(test_csv2vdb PRIVATE MOLTEN_CSV2VDB="$<TARGET_FILE:molten-csv2vdb>")
add_dependencies(test_csv2vdb molten-csv2vdb)
