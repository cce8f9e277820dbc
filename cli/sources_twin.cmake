# Mirror-twin section of `relsafe observability` (docs/trust.md; verify/twin_maps.hpp).
target_sources(relsafe_cli_lib PRIVATE ${CMAKE_CURRENT_LIST_DIR}/twin_report.cpp)
target_compile_definitions(relsafe_cli_lib PUBLIC RELSAFE_HAS_TWIN_MAPS)
