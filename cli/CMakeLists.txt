# The relsafe executable: one file per subcommand (<name>_command.cpp), registered in main.cpp. The CLI
# parses, dispatches to the libraries and writes files; it holds no math.
find_package(CLI11 REQUIRED)
add_library(relsafe_cli_lib STATIC
  certify_command.cpp
  commands.cpp
  consistency_command.cpp
  falsify_command.cpp
  observability_command.cpp
  observability_report.cpp
  interrupt.cpp
  option_parsing.cpp
  output_dir.cpp
  plot.cpp
  progress.cpp
  replay_command.cpp
  simulate_command.cpp
  simulation_report.cpp
  streamed_file.cpp
  synth_log_command.cpp
  twin_report.cpp)
target_include_directories(relsafe_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(relsafe_cli_lib PUBLIC relsafe::certify relsafe::verify relsafe::sim
                                             nlohmann_json::nlohmann_json fmt::fmt CLI11::CLI11)
relsafe_target_warnings(relsafe_cli_lib)

add_executable(relsafe main.cpp)
target_link_libraries(relsafe PRIVATE relsafe_cli_lib)
relsafe_target_warnings(relsafe)
install(TARGETS relsafe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
