# OpenMesh and OpenVDB's tools stay private: the public headers name only molten types and
# vdb_fwd.h, so code using the library does not pay for their headers.
molten_library(mesh
  SOURCES src/triangle_mesh.cpp src/mesh_io.cpp src/mesh_check.cpp src/voxelize.cpp src/winding_number.cpp
          src/emission_rules.cpp src/level_set_mesh.cpp src/snail.cpp src/voxel_size.cpp
  PUBLIC_DEPS molten::core molten::grid
  PRIVATE_DEPS OpenMeshCore TBB::tbb)
