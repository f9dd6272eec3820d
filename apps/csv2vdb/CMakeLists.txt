molten_app(molten-csv2vdb SOURCES main.cpp DEPS molten::grid TBB::tbb)
