# The relsafe executable: one file per subcommand (<name>_command.cpp), registered in main.cpp. The CLI
# parses, dispatches to the libraries and writes files; it holds no math.
find_package(CLI11 REQUIRED)
add_library(relsafe_cli_lib STATIC
  cell_scheduler.cpp
  certify_command.cpp
  check_proof_command.cpp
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
  sweep_command.cpp
  sweep_report.cpp
  synth_log_command.cpp
  twin_report.cpp)
# The sweep's cell scheduler: MPI when the build finds it (docs/sweep.md), else one process with threads.
option(RELSAFE_WITH_MPI "Distribute `relsafe sweep` over MPI ranks when MPI is found" ON)
if(RELSAFE_WITH_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API only
  find_package(MPI COMPONENTS CXX)
endif()
if(RELSAFE_WITH_MPI AND MPI_CXX_FOUND)
  target_sources(relsafe_cli_lib PRIVATE cell_scheduler_mpi.cpp)
  target_link_libraries(relsafe_cli_lib PRIVATE MPI::MPI_CXX)
  set(RELSAFE_SWEEP_MPI ON CACHE INTERNAL "relsafe sweep is built with MPI")
else()
  target_sources(relsafe_cli_lib PRIVATE cell_scheduler_single.cpp)
  set(RELSAFE_SWEEP_MPI OFF CACHE INTERNAL "relsafe sweep is built with MPI")
endif()
target_include_directories(relsafe_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(relsafe_cli_lib PUBLIC relsafe::certify relsafe::proofcheck relsafe::verify relsafe::sim
                                             nlohmann_json::nlohmann_json fmt::fmt CLI11::CLI11)
relsafe_target_warnings(relsafe_cli_lib)
relsafe_glue_code(relsafe_cli_lib)  # uninstrumented under the `ci` preset (cmake/RelsafeHelpers.cmake)
# Unity build in two batches of eleven files (relsafe_unity_build): CLI11 (header-only), nlohmann/json, fmt and the
# relsafe headers are parsed and their inline functions compiled once per batch instead of once per file (300 -> 170
# CPU-s under the `ci` preset with batches of six, docs/performance.md). Qualify a name that two relsafe namespaces
# declare (verify::ReplayResult, sim::ReplayResult): a file's `using namespace` reaches the files after it in its
# batch.
relsafe_unity_build(relsafe_cli_lib 11)

add_executable(relsafe main.cpp)
target_link_libraries(relsafe PRIVATE relsafe_cli_lib)
relsafe_target_warnings(relsafe)
relsafe_glue_code(relsafe)
relsafe_sanitized_executable(relsafe)
install(TARGETS relsafe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
