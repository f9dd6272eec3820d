# The install_consumer test (cmake -P): installs the build BUILD_DIR into WORK_DIR/prefix, runs the
# installed molten-farm, makes a constant grid with the installed molten-csv2vdb, then configures,
# builds and runs CONSUMER_DIR against the prefix with the compiler, generator and flags of the
# build (read from its cache). Any failing step fails the test.
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status)
  if(NOT status EQUAL 0)
    list(JOIN ARGN " " command)
    message(FATAL_ERROR "install_consumer: failed (${status}): ${command}")
  endif()
endfunction()

set(prefix ${WORK_DIR}/prefix)
set(consumer ${WORK_DIR}/consumer)
file(REMOVE_RECURSE ${prefix} ${consumer})
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
# The installed molten-farm finds its helper, moltenlib.py, under the prefix.
run(${prefix}/bin/molten-farm --help OUTPUT_QUIET)

# A dense 4×4×4 box of the value 2, voxel size 1, cell (0,0,0) centred on the origin.
string(REPEAT "2\n" 64 cells)
file(WRITE ${consumer}/constant.csv "value\n${cells}")
run(${prefix}/bin/molten-csv2vdb ${consumer}/constant.csv ${consumer}/constant.vdb
    --dims 4 4 4 --quiet)

load_cache(${BUILD_DIR} READ_WITH_PREFIX build_ CMAKE_GENERATOR CMAKE_BUILD_TYPE)
string(TOUPPER "CMAKE_CXX_FLAGS_${build_CMAKE_BUILD_TYPE}" config_flags)
set(settings CMAKE_CXX_COMPILER CMAKE_CXX_COMPILER_LAUNCHER CMAKE_BUILD_TYPE CMAKE_CXX_FLAGS
             ${config_flags} CMAKE_EXE_LINKER_FLAGS)
load_cache(${BUILD_DIR} READ_WITH_PREFIX build_ ${settings})
set(definitions -DCMAKE_PREFIX_PATH=${prefix})
foreach(setting ${settings})
  list(APPEND definitions "-D${setting}=${build_${setting}}")
endforeach()
run(${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${consumer}/build -G ${build_CMAKE_GENERATOR}
    ${definitions})
run(${CMAKE_COMMAND} --build ${consumer}/build)
run(${consumer}/build/consumer ${consumer}/constant.vdb 2)
