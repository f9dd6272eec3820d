# The bare OpenVDB call molten-voxelize is measured against (bench/voxelize/run.sh).
molten_app(molten-bench-mesh-to-level-set SOURCES bare_mesh_to_level_set.cpp
           DEPS molten::mesh OpenVDB::openvdb TBB::tbb)
