# relsafe::certify: the interval type, the prover (soundness first), QP feasibility, assumption checks,
# the certificate; and the end-to-end test of `relsafe certify`.
foreach(t interval prover lagrangian feasibility assumptions certificate)
  relsafe_add_test(NAME certify_${t}_test SOURCES ${t}_test.cpp LIBS relsafe::certify LABELS unit)
endforeach()
# heavier proofs: optimized builds only (the asan preset runs the `unit` label and does not build them)
if(NOT RELSAFE_SANITIZE)
  relsafe_add_test(NAME certify_proofs_test SOURCES proofs_test.cpp LIBS relsafe::certify LABELS proof)
endif()
if(RELSAFE_BUILD_CLI)
  add_test(NAME certify_cli COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/certify_cli_test.sh
    $<TARGET_FILE:relsafe> ${PROJECT_SOURCE_DIR})
  set_tests_properties(certify_cli PROPERTIES LABELS cli TIMEOUT 600)
endif()
