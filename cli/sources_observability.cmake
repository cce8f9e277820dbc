# `relsafe observability` and the Gramian report of `relsafe simulate --gramian-window` (docs/observability.md).
target_sources(relsafe_cli_lib PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/observability_command.cpp
  ${CMAKE_CURRENT_LIST_DIR}/observability_report.cpp)
target_compile_definitions(relsafe_cli_lib PUBLIC RELSAFE_HAS_OBSERVABILITY_COMMAND)
