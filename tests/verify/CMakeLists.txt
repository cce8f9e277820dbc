# relsafe::verify: claims, falsifier, exact re-check, Markov step, counterexamples (docs/claims.md);
# observability maps, the Gramian and the sensor-geometry search (docs/observability.md); twin maps.
# COST: with one ctest test per suite (the `ci` preset), a fresh tree starts these suites early:
# the falsifier's suite alone takes about 40 s under the sanitizers.
relsafe_add_test(NAME verify_unit_tests LABELS unit COST 3 LIBS relsafe::verify SOURCES
  activation_test.cpp
  centralized_test.cpp
  claims_test.cpp
  counterexample_test.cpp
  exact_test.cpp
  falsifier_test.cpp
  markov_test.cpp
  sampled_test.cpp
  observability_test.cpp
  sensor_geometry_test.cpp
  twin_maps_test.cpp)
# Two tests check internal headers of verify/src: the falsifier's dual numbers and the map kernel's
# cos(acos(x) / 3).
target_include_directories(verify_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/verify/src/claims
                                                     ${PROJECT_SOURCE_DIR}/verify/src/observability)
