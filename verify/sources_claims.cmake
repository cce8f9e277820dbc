# Claims, falsifier, exact re-check, Markov step and counterexamples (docs/claims.md).
# CORE::Expr (exact square roots) needs CGAL's Core component.
find_package(CGAL 5.5 REQUIRED COMPONENTS Core)
target_sources(relsafe_verify PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/src/claims.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/exact.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/falsifier.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/ipopt_refine.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/markov.cpp)
target_link_libraries(relsafe_verify PRIVATE CGAL::CGAL_Core)
target_sources(relsafe_verify PRIVATE ${CMAKE_CURRENT_LIST_DIR}/src/counterexample.cpp)
target_link_libraries(relsafe_verify PRIVATE yaml-cpp)
