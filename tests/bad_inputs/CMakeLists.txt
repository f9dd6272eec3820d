# docs/BAD_INPUTS.md's rows for molten-render, molten-voxelize, molten-imgtool and molten-snail:
# each tool run end to end on a bad input, its exit code, message and (absent) output checked.
molten_test(test_bad_inputs SOURCES test_bad_inputs.cpp DEPS molten::grid OpenVDB::openvdb)
target_compile_definitions(test_bad_inputs PRIVATE
  MOLTEN_RENDER="$<TARGET_FILE:molten-render>"
  MOLTEN_VOXELIZE="$<TARGET_FILE:molten-voxelize>"
  MOLTEN_IMGTOOL="$<TARGET_FILE:molten-imgtool>"
  MOLTEN_SNAIL="$<TARGET_FILE:molten-snail>")
add_dependencies(test_bad_inputs molten-render molten-voxelize molten-imgtool molten-snail)
