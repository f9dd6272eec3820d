molten_app(molten-voxelize SOURCES main.cpp DEPS molten::mesh TBB::tbb)
