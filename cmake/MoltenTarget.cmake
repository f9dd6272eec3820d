# Shared settings for every molten target: warnings on, and an error for any warning in CI.
include(${CMAKE_CURRENT_LIST_DIR}/MoltenInstall.cmake)

option(MOLTEN_WERROR "Treat warnings in molten's own code as errors" OFF)

function(molten_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  if(MOLTEN_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# molten_library(NAME SOURCES... DEPS...): a library in libs/NAME with public headers in include/,
# installed and exported as molten::NAME.
function(molten_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(molten_${name} STATIC ${ARG_SOURCES})
  add_library(molten::${name} ALIAS molten_${name})
  set_target_properties(molten_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(molten_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(molten_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  molten_target_defaults(molten_${name})
  molten_install_library(molten_${name})
endfunction()

# molten_app(EXECUTABLE SOURCES... DEPS...): a thin command-line tool that runs in molten::cli's
# runTool (installed when in apps/).
function(molten_app exe)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${exe} ${ARG_SOURCES})
  target_link_libraries(${exe} PRIVATE ${ARG_DEPS} molten::cli)
  molten_target_defaults(${exe})
  molten_install_app(${exe})
endfunction()
