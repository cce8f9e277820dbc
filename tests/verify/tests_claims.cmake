# Claims, falsifier, exact re-check, Markov step and counterexamples of relsafe::verify
# (docs/claims.md): unit and RapidCheck property tests, and the end-to-end test of
# `relsafe falsify` / `relsafe counterexample`.
find_package(CGAL 5.5 REQUIRED COMPONENTS Core)
foreach(t claims exact falsifier markov counterexample)
  relsafe_add_test(NAME verify_${t}_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/${t}_test.cpp
    LIBS relsafe::verify LABELS unit)
endforeach()
# claims_test checks the falsifier's dual numbers (an internal header of verify/src).
target_include_directories(verify_claims_test PRIVATE ${PROJECT_SOURCE_DIR}/verify/src)
if(RELSAFE_BUILD_CLI)
  add_test(NAME falsify_cli COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/falsify_cli_test.sh
    $<TARGET_FILE:relsafe> ${PROJECT_SOURCE_DIR})
  set_tests_properties(falsify_cli PROPERTIES LABELS cli TIMEOUT 300)
endif()
