# relsafe::sim — simulation and I/O over the core: parameter sets and scenarios (YAML), the closed-loop
# simulator and Monte Carlo campaigns, UWB logs and replay, NEES consistency statistics, the neighbour grid of
# a swarm.
add_library(relsafe_sim
  src/consistency.cpp
  src/estimator_fields.cpp
  src/estimator_options.cpp
  src/input_text.cpp
  src/neighbour_grid.cpp
  src/parameter_schema.cpp
  src/params.cpp
  src/replay.cpp
  src/robot_workers.cpp
  src/scenario.cpp
  src/simulator.cpp
  src/statistics.cpp
  src/summary_json.cpp
  src/synthetic_log.cpp
  src/uwb_log.cpp
  src/yaml_fields.cpp)
add_library(relsafe::sim ALIAS relsafe_sim)
set_target_properties(relsafe_sim PROPERTIES EXPORT_NAME sim OUTPUT_NAME relsafe_sim)
target_include_directories(relsafe_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(relsafe_sim PUBLIC relsafe::core nlohmann_json::nlohmann_json Threads::Threads PRIVATE yaml-cpp fmt::fmt)
relsafe_target_warnings(relsafe_sim)
relsafe_unity_build(relsafe_sim 8)

install(TARGETS relsafe_sim EXPORT relsafeTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
