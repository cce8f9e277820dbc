# `relsafe falsify` and `relsafe counterexample` (verify layer: claims, falsifier, counterexamples).
target_sources(relsafe_cli_lib PRIVATE ${CMAKE_CURRENT_LIST_DIR}/falsify_command.cpp)
target_compile_definitions(relsafe_cli_lib PUBLIC RELSAFE_HAS_FALSIFY_COMMAND)
