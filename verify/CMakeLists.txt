# relsafe::verify — the analysis layer, one folder of src/ per job:
#   claims/         claims as data, falsifier (NLopt, Ipopt), exact re-check (CGAL Gmpq, CORE::Expr),
#                   Theorem 6's Markov step, counterexamples and their replay (docs/claims.md)
#   observability/  information matrix and maps, exact tag-geometry predicates (CGAL), the observability
#                   Gramian, layout files and comparison, adversarial sensor-geometry search (docs/observability.md)
#   twin/           mirror-twin maps of a tag layout (docs/trust.md)
find_package(CGAL 5.5 REQUIRED COMPONENTS Core)
find_package(NLopt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

add_library(relsafe_verify
  src/deadline.cpp
  src/verify_info.cpp
  src/claims/claims.cpp
  src/claims/claims_json.cpp
  src/claims/counterexample.cpp
  src/claims/exact.cpp
  src/claims/falsifier.cpp
  src/claims/ipopt_refine.cpp
  src/claims/markov.cpp
  src/observability/degeneracy.cpp
  src/observability/observability.cpp
  src/observability/observability_gramian.cpp
  src/observability/observability_map.cpp
  src/observability/observability_rows.cpp
  src/observability/sensor_geometry.cpp
  src/observability/sensor_geometry_search.cpp
  src/twin/twin_maps.cpp)
add_library(relsafe::verify ALIAS relsafe_verify)
set_target_properties(relsafe_verify PROPERTIES EXPORT_NAME verify OUTPUT_NAME relsafe_verify)
target_include_directories(relsafe_verify PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(relsafe_verify
  PUBLIC relsafe::sim CGAL::CGAL nlohmann_json::nlohmann_json
  PRIVATE CGAL::CGAL_Core NLopt::nlopt PkgConfig::IPOPT yaml-cpp fmt::fmt)
relsafe_target_warnings(relsafe_verify)
relsafe_unity_build(relsafe_verify 8)

# The map's row kernel (no CGAL in it) is compiled without -frounding-math (CGAL's, needed by its
# interval filters; it makes sqrt an opaque call) and with -fno-math-errno and -fno-trapping-math, so
# that its loop over poses vectorizes; no FP trap is ever enabled and the map runs in the default
# rounding mode, so no result changes. -ffp-contract=off: no multiply–add is fused (g++ fuses by default
# wherever the target has FMA, as its AVX-512 clone does), so every clone gives the bits of the
# pointwise functions.
set_source_files_properties(src/observability/observability_rows.cpp
  PROPERTIES COMPILE_OPTIONS "-fno-rounding-math;-fno-math-errno;-fno-trapping-math;-ffp-contract=off")

install(TARGETS relsafe_verify EXPORT relsafeTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
