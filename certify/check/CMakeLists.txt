# relsafe::proofcheck — the independent checker of proof files (docs/certify.md, "Proofs anyone can check"):
# GMP integers (gmpxx), the core's formulas and the header-only claim functions (verify/claim_functions.hpp,
# certify/reduced_claims.hpp). It links no analysis library: no CGAL, no NLopt, no Ipopt.
add_library(relsafe_proofcheck STATIC src/proof_check.cpp src/exact_proofs.cpp src/dyadic_interval.cpp)
add_library(relsafe::proofcheck ALIAS relsafe_proofcheck)
set_target_properties(relsafe_proofcheck PROPERTIES EXPORT_NAME proofcheck OUTPUT_NAME relsafe_proofcheck)
target_include_directories(relsafe_proofcheck
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_SOURCE_DIR}/verify/include ${PROJECT_SOURCE_DIR}/certify/include ${PROJECT_SOURCE_DIR}/core/sim/include)
target_link_libraries(relsafe_proofcheck PUBLIC relsafe::core nlohmann_json::nlohmann_json GMP::gmpxx)
relsafe_target_warnings(relsafe_proofcheck)

install(TARGETS relsafe_proofcheck EXPORT relsafeTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(FILES ${PROJECT_SOURCE_DIR}/cmake/RelsafeGMP.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/relsafe)
