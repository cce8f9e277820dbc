# End-to-end tests of the relsafe command line, as a user runs it: cli_test.sh (simulate, replay,
# consistency), one script per analysis command, and the hostile-input scripts: refusals of bad input,
# outputs and figures that nothing in an input can subvert, memory and time bounds.
# The scripts read JSON with the Python interpreter CMake found (RELSAFE_PYTHON), never a bare python3.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
foreach(t cli certify_cli proof_cli sweep_cli falsify_cli observability_cli twin_cli swarm_cli realdata_cli hostile_inputs hostile_outputs hostile_bounds)
  add_test(NAME ${t} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${t}_test.sh $<TARGET_FILE:relsafe> ${PROJECT_SOURCE_DIR})
  set_tests_properties(${t} PROPERTIES LABELS cli TIMEOUT 600 ENVIRONMENT "RELSAFE_PYTHON=${Python3_EXECUTABLE}")
endforeach()
# `relsafe sweep` under mpirun against the single-process run; a build without MPI checks that mpirun
# is refused and reports the test skipped (exit 77). OpenMPI's own allocations are not leaks of ours.
set(sweep_mpi_env "RELSAFE_PYTHON=${Python3_EXECUTABLE}" "RELSAFE_SWEEP_MPI=${RELSAFE_SWEEP_MPI}")
if(RELSAFE_SANITIZE)
  list(APPEND sweep_mpi_env "ASAN_OPTIONS=detect_leaks=0")
endif()
add_test(NAME sweep_mpi_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_mpi_cli_test.sh $<TARGET_FILE:relsafe> ${PROJECT_SOURCE_DIR})
set_tests_properties(sweep_mpi_cli PROPERTIES LABELS cli TIMEOUT 600 SKIP_RETURN_CODE 77 ENVIRONMENT "${sweep_mpi_env}")
# A fresh build tree has no ctest cost data, and ctest -j starts the tests in the order they were added: the
# slowest scripts (their seconds under the `ci` preset) start first, so that none of them is the last to finish.
set_tests_properties(hostile_bounds PROPERTIES COST 15)
set_tests_properties(hostile_outputs PROPERTIES COST 10)
set_tests_properties(observability_cli PROPERTIES COST 9)
set_tests_properties(certify_cli PROPERTIES COST 8)
set_tests_properties(proof_cli PROPERTIES COST 12)
set_tests_properties(sweep_cli PROPERTIES COST 60)
set_tests_properties(sweep_mpi_cli PROPERTIES COST 30)
set_tests_properties(swarm_cli PROPERTIES COST 16)
set_tests_properties(twin_cli PROPERTIES COST 13)
set_tests_properties(cli falsify_cli PROPERTIES COST 10)
set_tests_properties(hostile_inputs PROPERTIES COST 9)
set_tests_properties(realdata_cli PROPERTIES COST 7)
# The failure-to-status mapping of the command line.
relsafe_add_test(NAME cli_unit_tests LABELS unit LIBS relsafe_cli_lib SOURCES exit_status_test.cpp)
