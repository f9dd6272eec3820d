molten_app(molten-render SOURCES main.cpp DEPS molten::render TBB::tbb)
