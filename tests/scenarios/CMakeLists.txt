relsafe_add_test(NAME thesis_scenarios_test SOURCES thesis_scenarios_test.cpp LIBS relsafe::core LABELS scenario)
