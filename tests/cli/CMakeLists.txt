add_test(NAME cli_end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:relsafe> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_end_to_end PROPERTIES LABELS cli TIMEOUT 300)
add_test(NAME cli_hostile_outputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hostile_outputs_test.sh $<TARGET_FILE:relsafe> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_hostile_outputs PROPERTIES LABELS cli TIMEOUT 300)
