# Every chart script on toy settings (scripts/make-charts.sh --quick) into the build tree, not
# docs/charts, so that the charts cannot rot. It needs the chart helpers in bench/.
if(MOLTEN_BUILD_BENCH)
  add_test(NAME charts_quick
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/make-charts.sh --quick
                   --out-dir ${CMAKE_CURRENT_BINARY_DIR}/charts_quick --build-dir ${CMAKE_BINARY_DIR})
  set_tests_properties(charts_quick PROPERTIES TIMEOUT 600)
endif()
