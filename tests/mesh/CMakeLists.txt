molten_test(test_mesh
  SOURCES test_mesh_check.cpp test_mesh_io.cpp test_voxelize.cpp test_voxel_size.cpp test_snail.cpp
          test_level_set_mesh.cpp
  DEPS molten::mesh OpenVDB::openvdb)

# The tools end to end: exit codes of --check (0 closed manifold, 2 otherwise), a full run on the
# bundled snail, and no output left behind when the mesh is refused.
set(bundled_snail ${PROJECT_SOURCE_DIR}/data/meshes/snail_10k.ply)
add_test(NAME molten_voxelize.check_closed COMMAND molten-voxelize --check ${bundled_snail})
add_test(NAME molten_voxelize.check_open_exits_2
  COMMAND sh -c "printf 'v 0 0 0\\nv 1 0 0\\nv 0 1 0\\nv 0 0 1\\nf 1 3 2\\nf 1 2 4\\nf 2 3 4\\n' > open.obj; \
$<TARGET_FILE:molten-voxelize> --check open.obj; test $? -eq 2"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME molten_voxelize.refused_mesh_writes_nothing
  COMMAND sh -c "rm -f refused.vdb; printf 'v 0 0 0\\nv 1 0 0\\nv 0 1 0\\nv 0 0 1\\nf 1 3 2\\nf 1 2 4\\nf 2 3 4\\n' > open.obj; \
$<TARGET_FILE:molten-voxelize> open.obj -o refused.vdb --resolution 8; test $? -eq 2 && test ! -e refused.vdb"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME molten_voxelize.bundled_snail_temperature_rgb
  COMMAND molten-voxelize ${bundled_snail} -o ${CMAKE_CURRENT_BINARY_DIR}/snail_Le.vdb
          --resolution 48 --rule temperature --bake-rgb --quiet)
