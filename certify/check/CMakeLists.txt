# relsafe::proofcheck — the independent checker of proof files (docs/certify.md, "Proofs anyone can check"):
# GMP rationals (gmpxx), the core's formulas and the header-only claim functions (verify/claim_functions.hpp,
# certify/reduced_claims.hpp). It links no analysis library: no CGAL, no NLopt, no Ipopt.
find_library(RELSAFE_GMPXX_LIBRARY gmpxx REQUIRED)
find_library(RELSAFE_GMP_LIBRARY gmp REQUIRED)
add_library(relsafe_proofcheck STATIC src/proof_check.cpp src/rational_interval.cpp)
add_library(relsafe::proofcheck ALIAS relsafe_proofcheck)
target_include_directories(relsafe_proofcheck
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${PROJECT_SOURCE_DIR}/verify/include ${PROJECT_SOURCE_DIR}/certify/include ${PROJECT_SOURCE_DIR}/core/sim/include)
target_link_libraries(relsafe_proofcheck PUBLIC relsafe::core nlohmann_json::nlohmann_json ${RELSAFE_GMPXX_LIBRARY} ${RELSAFE_GMP_LIBRARY})
relsafe_target_warnings(relsafe_proofcheck)
