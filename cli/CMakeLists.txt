add_library(relsafe_cli_lib STATIC
  output_dir.cpp
  plot.cpp
  progress.cpp
  simulate_command.cpp
  simulation_report.cpp)
target_include_directories(relsafe_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(relsafe_cli_lib PUBLIC relsafe::core nlohmann_json::nlohmann_json fmt::fmt)
relsafe_target_warnings(relsafe_cli_lib)

add_executable(relsafe main.cpp)
target_link_libraries(relsafe PRIVATE relsafe_cli_lib CLI11::CLI11)
relsafe_target_warnings(relsafe)
install(TARGETS relsafe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
