relsafe_add_test(NAME replay_test SOURCES replay_test.cpp LIBS relsafe::core LABELS unit)
