# relsafe::certify: the interval type, the prover (soundness first), QP feasibility, assumption checks,
# the certificate, the proof checker's rational intervals.
# COST: with one ctest test per suite (the `ci` preset), a fresh tree starts these suites early:
# about 100 s in all under the sanitizers, the slowest suite 40 s.
relsafe_add_test(NAME certify_unit_tests LABELS unit COST 4 LIBS relsafe::certify relsafe::proofcheck CGAL::CGAL_Core SOURCES
  assumptions_test.cpp
  attained_margin_test.cpp
  certificate_test.cpp
  exact_multipliers_test.cpp
  exact_proofs_test.cpp
  family_conformance_test.cpp
  feasibility_test.cpp
  joint_feasibility_test.cpp
  interval_test.cpp
  lagrangian_test.cpp
  measured_errors_test.cpp
  proofcheck_test.cpp
  prover_test.cpp
  sweep_test.cpp
  symmetry_test.cpp)
# The scalar-conformance suite evaluates the families in verify's exact scalars (an internal header).
target_include_directories(certify_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/verify/src/claims)
# The heavier proofs (label `proof`).
relsafe_add_test(NAME certify_proof_tests LABELS proof COST 100 LIBS relsafe::certify SOURCES proofs_test.cpp)
