# cmake -P script run after a test executable is linked (relsafe_discover_suites, cmake/RelsafeHelpers.cmake):
# lists the executable's GoogleTest tests and writes CTEST_FILE, one ctest test per test suite, which runs the
# suite's tests in one process (--gtest_filter=Suite.*), named TEST_TARGET:Suite (two executables may have a suite
# of the same name). Inputs (-D): TEST_TARGET, TEST_EXECUTABLE, TEST_WORKING_DIR,
# TEST_PROPERTIES (a list of ctest properties and values for every suite), CTEST_FILE, TEST_DISCOVERY_TIMEOUT.
# A suite's disabled tests stay disabled (no --gtest_also_run_disabled_tests), as gtest_discover_tests leaves
# them; a suite whose tests are all disabled gets no ctest test.
cmake_minimum_required(VERSION 3.25)

if(NOT EXISTS "${TEST_EXECUTABLE}")
  message(FATAL_ERROR "relsafe_discover_suites: test executable ${TEST_EXECUTABLE} does not exist")
endif()
execute_process(COMMAND "${TEST_EXECUTABLE}" --gtest_list_tests
                WORKING_DIRECTORY "${TEST_WORKING_DIR}"
                TIMEOUT ${TEST_DISCOVERY_TIMEOUT}
                OUTPUT_VARIABLE listing
                RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "relsafe_discover_suites: ${TEST_EXECUTABLE} --gtest_list_tests failed (${result}):\n${listing}")
endif()

# The listing: a line "Suite." (or "Prefix/Suite/0.  # TypeParam = ...") per suite, then "  Test" (or
# "  Test/0  # GetParam() = ...") per test of it.
string(REPLACE ";" "\\;" listing "${listing}")
string(REPLACE "\n" ";" lines "${listing}")
set(suites)
set(suite "")
set(enabled_count_of_suite 0)
macro(close_suite)
  if(NOT suite STREQUAL "" AND enabled_count_of_suite GREATER 0)
    list(APPEND suites "${suite}")
  endif()
endmacro()
foreach(line IN LISTS lines)
  if(line STREQUAL "" OR line MATCHES "^Running main\\(\\)")
    continue()
  endif()
  if(NOT line MATCHES "^  ")
    close_suite()
    string(REGEX REPLACE "\\.( *#.*)?$" "" suite "${line}")
    if(NOT suite MATCHES "^[-A-Za-z0-9_/]+$")
      message(FATAL_ERROR "relsafe_discover_suites: unexpected suite name '${suite}' in ${TEST_EXECUTABLE}")
    endif()
    set(enabled_count_of_suite 0)
    set(suite_disabled OFF)
    if(suite MATCHES "(^|/)DISABLED_")
      set(suite_disabled ON)
    endif()
  else()
    string(STRIP "${line}" test)
    string(REGEX REPLACE " +#.*" "" test "${test}")
    if(NOT suite_disabled AND NOT test MATCHES "^DISABLED_")
      math(EXPR enabled_count_of_suite "${enabled_count_of_suite} + 1")
    endif()
  endif()
endforeach()
close_suite()

set(script "")
foreach(suite IN LISTS suites)
  set(name "${TEST_TARGET}:${suite}")
  string(APPEND script
    "add_test([==[${name}]==] [==[${TEST_EXECUTABLE}]==] [==[--gtest_filter=${suite}.*]==])\n"
    "set_tests_properties([==[${name}]==] PROPERTIES WORKING_DIRECTORY [==[${TEST_WORKING_DIR}]==]")
  foreach(p IN LISTS TEST_PROPERTIES)
    string(APPEND script " [==[${p}]==]")
  endforeach()
  string(APPEND script ")\n")
endforeach()
file(WRITE "${CTEST_FILE}" "${script}")
