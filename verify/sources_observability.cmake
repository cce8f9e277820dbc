# Observability module of relsafe::verify: information matrix and maps, exact tag-geometry predicates
# (CGAL), observability Gramian, layout files, layout comparison and the adversarial sensor-geometry
# search (NLopt). See docs/observability.md.
target_sources(relsafe_verify PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/src/degeneracy.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/observability.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/observability_gramian.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/observability_map.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/observability_rows.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/sensor_geometry.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/sensor_geometry_search.cpp)
# Layout files are YAML (read with yaml-cpp, found by the top-level CMakeLists.txt).
target_link_libraries(relsafe_verify PRIVATE yaml-cpp)
# The map's row kernel (src/observability_rows.cpp, no CGAL in it) is compiled without -frounding-math
# (CGAL's, needed by its interval filters; it makes sqrt an opaque call) and with -fno-math-errno and
# -fno-trapping-math, so that its loop over poses vectorizes; no FP trap is ever enabled and the map
# runs in the default rounding mode, so no result changes. -ffp-contract=off: no multiply–add is fused
# (g++ fuses by default wherever the target has FMA, as its AVX-512 clone does), so every clone gives
# the bits of the pointwise functions.
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/src/observability_rows.cpp
                            PROPERTIES COMPILE_OPTIONS "-fno-rounding-math;-fno-math-errno;-fno-trapping-math;-ffp-contract=off")
