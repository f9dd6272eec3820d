# install_consumer: `cmake --install` of this build, then a separate project using it through
# find_package(molten) (tests/install/consumer), built with the same compiler and flags. Not in
# the fuzz build, whose libraries are compiled for libFuzzer and only partly built.
if(NOT MOLTEN_FUZZ)
  add_test(NAME install_consumer
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR} -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
      -P ${CMAKE_CURRENT_SOURCE_DIR}/install_and_use.cmake)
endif()
