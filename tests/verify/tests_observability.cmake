# Observability module of relsafe::verify (docs/observability.md): unit and property tests, and the
# end-to-end test of `relsafe observability` (and of the Gramian in `relsafe simulate`).
relsafe_add_test(NAME observability_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/observability_test.cpp
  LIBS relsafe::verify LABELS unit)
# observability_test checks the kernel's cos(acos(x) / 3) (an internal header of verify/src).
target_include_directories(observability_test PRIVATE ${PROJECT_SOURCE_DIR}/verify/src)
relsafe_add_test(NAME sensor_geometry_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/sensor_geometry_test.cpp
  LIBS relsafe::verify LABELS unit)
if(RELSAFE_BUILD_CLI)
  add_test(NAME observability_cli COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/observability_cli_test.sh
    $<TARGET_FILE:relsafe> ${PROJECT_SOURCE_DIR})
  set_tests_properties(observability_cli PROPERTIES LABELS cli TIMEOUT 300)
endif()
