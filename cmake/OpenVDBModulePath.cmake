# Debian ships FindOpenVDB.cmake in its multiarch CMake directory, not on the default module path:
# add that directory, for molten's own build and for projects using the installed package.
foreach(dir ${CMAKE_SYSTEM_LIBRARY_PATH} /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE} /usr/local/lib)
  if(EXISTS "${dir}/cmake/OpenVDB/FindOpenVDB.cmake")
    list(APPEND CMAKE_MODULE_PATH "${dir}/cmake/OpenVDB")
    break()
  endif()
endforeach()
