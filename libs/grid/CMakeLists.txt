molten_library(grid
  SOURCES src/vdb_io.cpp src/grid_summary.cpp src/csv_fields.cpp src/csv_columns.cpp
    src/csv_rows.cpp src/csv_lattice.cpp src/csv_dense_order.cpp src/csv_import.cpp src/emission_field.cpp
  PUBLIC_DEPS molten::core OpenVDB::openvdb TBB::tbb)
