# relsafe::core — the robot-side math: SE(2) kinematics, relative dynamics, range model, EKF/DEKF and the
# twin-aware bank, nominal controllers, the barrier and every condition family, the exact safety QP and
# filter. Depends on Eigen only; nothing here reads a file.
add_library(relsafe_core
  src/conditions.cpp
  src/controllers.cpp
  src/ekf.cpp
  src/ekf_joint.cpp
  src/mirror_twin.cpp
  src/random.cpp
  src/safety_filter.cpp
  src/safety_qp_multi.cpp
  src/twin_ekf.cpp)
add_library(relsafe::core ALIAS relsafe_core)
set_target_properties(relsafe_core PROPERTIES EXPORT_NAME core OUTPUT_NAME relsafe_core)
configure_file(include/relsafe/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/relsafe/version.hpp @ONLY)
target_include_directories(relsafe_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(relsafe_core PUBLIC cxx_std_20)
target_link_libraries(relsafe_core PUBLIC Eigen3::Eigen PRIVATE fmt::fmt)
relsafe_target_warnings(relsafe_core)
relsafe_unity_build(relsafe_core 8)

install(TARGETS relsafe_core EXPORT relsafeTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/relsafe/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/relsafe)

add_subdirectory(sim)
