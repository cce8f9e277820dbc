# Unit and property tests of relsafe::core: one executable per header, <header>_test.cpp.
# All carry the `unit` label (run under ASan + UBSan in CI with the asan preset).
find_package(NLopt REQUIRED)  # general NLP solver: the oracle for the exact safety QP

set(RELSAFE_CORE_TESTS
  se2
  relative_dynamics
  range_model
  conditions
  safety_filter
  ekf
  random
  params
  generators)

foreach(t IN LISTS RELSAFE_CORE_TESTS)
  relsafe_add_test(NAME core_${t}_test SOURCES ${t}_test.cpp LIBS relsafe::core LABELS unit)
endforeach()

relsafe_add_test(NAME core_safety_qp_test SOURCES safety_qp_test.cpp LIBS relsafe::core NLopt::nlopt LABELS unit)
