# What `cmake --install` puts under the prefix: the tools of apps/ and molten-farm in bin/ (with
# the scripts' helper moltenlib.py in share/molten/, where molten-farm looks for it), the
# libraries in lib/, their public headers in include/molten/, and the CMake package
# lib/cmake/molten (find_package(molten CONFIG) gives molten::core, molten::grid, ...).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(MOLTEN_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/molten)

# A library of libs/: its archive, its include/ tree, and its entry in the package's targets.
function(molten_install_library target)
  install(TARGETS ${target} EXPORT moltenTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# An executable is one of the installed tools when it lives under apps/ (bench/ programs are not).
set(MOLTEN_APPS_DIR ${PROJECT_SOURCE_DIR}/apps)
function(molten_install_app exe)
  cmake_path(IS_PREFIX MOLTEN_APPS_DIR "${CMAKE_CURRENT_SOURCE_DIR}" is_tool)
  if(is_tool)
    install(TARGETS ${exe} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endfunction()

install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/molten-farm DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/scripts/moltenlib.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/molten)

install(EXPORT moltenTargets NAMESPACE molten:: DESTINATION ${MOLTEN_INSTALL_CMAKEDIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/moltenConfig.cmake.in
  ${PROJECT_BINARY_DIR}/moltenConfig.cmake INSTALL_DESTINATION ${MOLTEN_INSTALL_CMAKEDIR})
# 0.x: a new minor version may change the interface.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/moltenConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/moltenConfig.cmake ${PROJECT_BINARY_DIR}/moltenConfigVersion.cmake
              ${CMAKE_CURRENT_LIST_DIR}/OpenVDBModulePath.cmake
        DESTINATION ${MOLTEN_INSTALL_CMAKEDIR})
