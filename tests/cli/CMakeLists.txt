# End-to-end tests of the relsafe command line, as a user runs it: cli_test.sh (simulate, replay,
# consistency), one script per analysis command, and hostile_bounds_test.sh (memory and time bounds under
# hostile input, across commands).
foreach(t cli certify_cli falsify_cli hostile_bounds observability_cli twin_cli)
  add_test(NAME ${t} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${t}_test.sh $<TARGET_FILE:relsafe> ${PROJECT_SOURCE_DIR})
  set_tests_properties(${t} PROPERTIES LABELS cli TIMEOUT 600)
endforeach()
