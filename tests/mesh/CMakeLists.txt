molten_test(test_mesh
  SOURCES test_mesh_check.cpp test_mesh_io.cpp test_voxelize.cpp test_voxel_size.cpp test_snail.cpp
  DEPS molten::mesh OpenVDB::openvdb)
