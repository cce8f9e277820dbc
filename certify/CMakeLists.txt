# relsafe::certify — interval branch-and-bound prover over verify's claims, QP-feasibility regions,
# assumption checks, the certificate (JSON + Markdown) and design-space sweeps. See docs/certify.md, docs/sweep.md.
add_library(relsafe_certify
  src/activation_room.cpp
  src/assumptions.cpp
  src/attained_margin.cpp
  src/certificate.cpp
  src/exact_multipliers.cpp
  src/feasibility.cpp
  src/joint_feasibility.cpp
  src/lagrangian.cpp
  src/markov_margin.cpp
  src/measured_errors.cpp
  src/proof_export.cpp
  src/prover.cpp
  src/sweep/cell.cpp
  src/sweep/report.cpp
  src/sweep/spec.cpp)
add_library(relsafe::certify ALIAS relsafe_certify)
set_target_properties(relsafe_certify PROPERTIES EXPORT_NAME certify OUTPUT_NAME relsafe_certify)
target_include_directories(relsafe_certify PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# CGAL::CGAL carries -frounding-math, which CGAL's interval arithmetic requires of every file using it.
target_link_libraries(relsafe_certify PUBLIC relsafe::verify CGAL::CGAL PRIVATE nlohmann_json::nlohmann_json fmt::fmt yaml-cpp Threads::Threads)
relsafe_target_warnings(relsafe_certify)
relsafe_unity_build(relsafe_certify 8)

install(TARGETS relsafe_certify EXPORT relsafeTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
add_subdirectory(check)
