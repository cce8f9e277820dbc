# `relsafe certify` (certify layer: prover, assumption checks, QP feasibility, certificate).
target_sources(relsafe_cli_lib PRIVATE ${CMAKE_CURRENT_LIST_DIR}/certify_command.cpp)
target_link_libraries(relsafe_cli_lib PUBLIC relsafe::certify)
target_compile_definitions(relsafe_cli_lib PUBLIC RELSAFE_HAS_CERTIFY_COMMAND)
