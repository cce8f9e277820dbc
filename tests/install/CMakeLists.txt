add_test(NAME install_find_package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install_find_package PROPERTIES LABELS install TIMEOUT 300)
