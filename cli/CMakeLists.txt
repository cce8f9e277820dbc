# The relsafe executable: one file per subcommand (<name>_command.cpp), registered in main.cpp.
add_library(relsafe_cli_lib STATIC
  consistency_command.cpp
  interrupt.cpp
  output_dir.cpp
  plot.cpp
  progress.cpp
  replay_command.cpp
  simulate_command.cpp
  simulation_report.cpp)
target_include_directories(relsafe_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(relsafe_cli_lib PUBLIC relsafe::core nlohmann_json::nlohmann_json fmt::fmt CLI11::CLI11)
relsafe_target_warnings(relsafe_cli_lib)

# Commands of the verify layer: each module adds its sources in cli/sources_<module>.cmake
# (target_sources on relsafe_cli_lib and a RELSAFE_HAS_<NAME>_COMMAND definition).
if(RELSAFE_BUILD_VERIFY)
  target_link_libraries(relsafe_cli_lib PUBLIC relsafe::verify)
  file(GLOB RELSAFE_CLI_MODULES ${CMAKE_CURRENT_SOURCE_DIR}/sources_*.cmake)
  foreach(module ${RELSAFE_CLI_MODULES})
    include(${module})
  endforeach()
endif()

add_executable(relsafe main.cpp)
target_link_libraries(relsafe PRIVATE relsafe_cli_lib)
relsafe_target_warnings(relsafe)
install(TARGETS relsafe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
