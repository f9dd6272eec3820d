add_executable(molten-bench-gen-sparse-csv gen_sparse_csv.cpp)
molten_target_defaults(molten-bench-gen-sparse-csv)
