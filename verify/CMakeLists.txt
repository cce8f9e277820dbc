# relsafe::verify — the analysis layer: claims, falsifier, exact re-check, observability.
# Each module lists its sources in its own verify/sources_<module>.cmake (target_sources on relsafe_verify).
find_package(CGAL 5.5 REQUIRED)
find_package(NLopt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

add_library(relsafe_verify src/verify_info.cpp)
add_library(relsafe::verify ALIAS relsafe_verify)
set_target_properties(relsafe_verify PROPERTIES EXPORT_NAME verify OUTPUT_NAME relsafe_verify)
target_include_directories(relsafe_verify PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(relsafe_verify PUBLIC relsafe::core CGAL::CGAL PRIVATE NLopt::nlopt PkgConfig::IPOPT fmt::fmt)
relsafe_target_warnings(relsafe_verify)

file(GLOB RELSAFE_VERIFY_MODULES ${CMAKE_CURRENT_SOURCE_DIR}/sources_*.cmake)
foreach(module ${RELSAFE_VERIFY_MODULES})
  include(${module})
endforeach()

install(TARGETS relsafe_verify EXPORT relsafeTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
