# The installed package, as a consumer project uses it (find_package(relsafe)); in a sanitized build the
# consumer is linked with the same sanitizers as the static libraries it links.
add_test(NAME install_find_package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR}
                                           ${PROJECT_SOURCE_DIR} "$<$<BOOL:${RELSAFE_SANITIZE}>:-fsanitize=address,undefined>")
set_tests_properties(install_find_package PROPERTIES LABELS install TIMEOUT 300)
