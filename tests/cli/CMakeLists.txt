# End-to-end tests of the relsafe command line, as a user runs it: cli_test.sh (simulate, replay,
# consistency), one script per analysis command, and the hostile-input scripts: refusals of bad input,
# outputs and figures that nothing in an input can subvert, memory and time bounds.
# The scripts read JSON with the Python interpreter CMake found (RELSAFE_PYTHON), never a bare python3.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
foreach(t cli certify_cli falsify_cli observability_cli twin_cli swarm_cli realdata_cli hostile_inputs hostile_outputs hostile_bounds)
  add_test(NAME ${t} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${t}_test.sh $<TARGET_FILE:relsafe> ${PROJECT_SOURCE_DIR})
  set_tests_properties(${t} PROPERTIES LABELS cli TIMEOUT 600 ENVIRONMENT "RELSAFE_PYTHON=${Python3_EXECUTABLE}")
endforeach()
# A fresh build tree has no ctest cost data, and ctest -j starts the tests in the order they were added: the
# slowest scripts (their seconds under the `ci` preset) start first, so that none of them is the last to finish.
set_tests_properties(hostile_bounds PROPERTIES COST 15)
set_tests_properties(hostile_outputs PROPERTIES COST 10)
set_tests_properties(observability_cli PROPERTIES COST 9)
set_tests_properties(certify_cli PROPERTIES COST 8)
# The failure-to-status mapping of the command line.
relsafe_add_test(NAME cli_unit_tests LABELS unit LIBS relsafe_cli_lib SOURCES exit_status_test.cpp)
