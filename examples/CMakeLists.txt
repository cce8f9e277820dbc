# Small programs that use the library API; each follows one section of the thesis.
add_executable(example1_walkthrough api/example1_walkthrough.cpp)
target_link_libraries(example1_walkthrough PRIVATE relsafe::core)
relsafe_target_warnings(example1_walkthrough)
if(RELSAFE_BUILD_TESTS)
  add_test(NAME example1_walkthrough COMMAND example1_walkthrough)
  # The walkthrough's conclusions must hold: Cor 1 admits v at the estimate, rejects it at the truth.
  set_tests_properties(example1_walkthrough PROPERTIES LABELS example
    PASS_REGULAR_EXPRESSION "Corollary 1 \\(4.5\\) at the estimate +a = \\[2, 0\\], b = 3 : a\\^T v = 2 -> admitted.*Corollary 1 \\(4.5\\) at the truth +a = \\[1, 0\\], b = 0 : a\\^T v = 1 -> rejected.*Proposition 1 at the estimate +a = \\[2, 0\\], b = -1 .*Proposition 2 at the estimate +a = \\[2, 0\\], b = -1 ")
endif()
