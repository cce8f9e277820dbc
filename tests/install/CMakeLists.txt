# The installed package, as a consumer project uses it (find_package(relsafe)); in a sanitized build the
# consumer is linked with the sanitizer runtimes of the static libraries it links (its own code uninstrumented).
add_test(NAME install_find_package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR}
                                           ${PROJECT_SOURCE_DIR} "$<$<BOOL:${RELSAFE_SANITIZE}>:-fsanitize=address,undefined>")
set_tests_properties(install_find_package PROPERTIES LABELS install TIMEOUT 600 COST 5)
if(RELSAFE_BUILD_PYTHON)
  # the interpreter's environment only (RELSAFE_PYTHON_ENV): the consumer's build must not preload a runtime
  string(REPLACE ";" " " python_env "${RELSAFE_INTERPRETER_SANITIZER_ENV}")
  set_tests_properties(install_find_package PROPERTIES ENVIRONMENT
                       "RELSAFE_PYTHON=${Python3_EXECUTABLE};RELSAFE_PYTHON_ENV=${python_env}")
endif()
