# Observability module of relsafe::verify: information matrix and maps, exact tag-geometry predicates
# (CGAL), observability Gramian, layout files, layout comparison and the adversarial sensor-geometry
# search (NLopt). See docs/observability.md.
target_sources(relsafe_verify PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/src/degeneracy.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/observability.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/observability_gramian.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/observability_map.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/sensor_geometry.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/sensor_geometry_search.cpp)
# Layout files are YAML (read with yaml-cpp, found by the top-level CMakeLists.txt).
target_link_libraries(relsafe_verify PRIVATE yaml-cpp)
