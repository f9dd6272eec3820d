# Shared settings for every molten target: warnings on, and an error for any warning in CI.
option(MOLTEN_WERROR "Treat warnings in molten's own code as errors" OFF)

function(molten_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  if(MOLTEN_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# molten_library(NAME SOURCES... DEPS...): a library in libs/NAME with public headers in include/.
function(molten_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(molten_${name} STATIC ${ARG_SOURCES})
  add_library(molten::${name} ALIAS molten_${name})
  target_include_directories(molten_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(molten_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  molten_target_defaults(molten_${name})
endfunction()

# molten_app(EXECUTABLE SOURCES... DEPS...): a thin command-line tool.
function(molten_app exe)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${exe} ${ARG_SOURCES})
  target_link_libraries(${exe} PRIVATE ${ARG_DEPS})
  molten_target_defaults(${exe})
endfunction()
