# scripts/molten-farm: --local runs on this machine, and Slurm job arrays on a one-node cluster
# that the farm_cluster fixture starts (from a generated configuration in the build tree) and
# stops, even when a test fails. Without a usable Slurm the cluster tests skip and say why.
set(farm_args $<TARGET_FILE:molten-render> $<TARGET_FILE:molten-imgtool>
              $<TARGET_FILE:molten-voxelize> ${PROJECT_SOURCE_DIR})
set(farm_cluster_dir ${CMAKE_CURRENT_BINARY_DIR}/slurm-cluster)
add_test(NAME farm_local COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/farm_local.sh ${farm_args})
add_test(NAME farm_cluster_start
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_cluster.sh start ${farm_cluster_dir})
add_test(NAME farm_cluster_stop
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_cluster.sh stop ${farm_cluster_dir})
add_test(NAME farm_slurm
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/farm_slurm.sh ${farm_args} ${farm_cluster_dir})
set_tests_properties(farm_cluster_start PROPERTIES FIXTURES_SETUP farm_cluster
                     SKIP_RETURN_CODE 77)
set_tests_properties(farm_cluster_stop PROPERTIES FIXTURES_CLEANUP farm_cluster)
set_tests_properties(farm_slurm PROPERTIES FIXTURES_REQUIRED farm_cluster)
set_tests_properties(farm_local farm_slurm PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 150)
