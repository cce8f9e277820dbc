# relsafe::core: Jacobians against finite differences, every family's half-plane (thesis numbers and
# property tests), the exact QPs against NLopt's SLSQP, the filter, the EKF, the mirror twin and the
# twin-aware bank, the multi-neighbour filter, the unicycle offset map, the seeded RNG and the public test
# generators.
find_package(NLopt REQUIRED)  # general NLP solver: the oracle for the exact safety QPs
relsafe_add_test(NAME core_unit_tests LABELS unit LIBS relsafe::core NLopt::nlopt SOURCES
  conditions_test.cpp
  contracts_test.cpp
  ekf_options_test.cpp
  ekf_test.cpp
  generators_test.cpp
  hypotheses_filter_test.cpp
  ldlt3_test.cpp
  mirror_twin_test.cpp
  multi_qp_test.cpp
  neighbour_filter_test.cpp
  random_test.cpp
  range_model_test.cpp
  relative_dynamics_test.cpp
  safety_filter_test.cpp
  safety_qp_test.cpp
  se2_test.cpp
  twin_ekf_test.cpp
  unicycle_test.cpp)
if(RELSAFE_BUILD_VERIFY)  # CGAL's exact rationals are the oracle of the mirror twin
  find_package(CGAL 5.5 REQUIRED)
  relsafe_add_test(NAME core_exact_tests LABELS unit LIBS relsafe::core CGAL::CGAL SOURCES twin_exact_test.cpp)
endif()
# Counts global operator new around an EKF step and a filter call: its own executable.
relsafe_add_test(NAME core_alloc_tests LABELS unit LIBS relsafe::core SOURCES twin_alloc_test.cpp)
