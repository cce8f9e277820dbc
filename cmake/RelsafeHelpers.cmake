# Warnings for relsafe's own targets only (never imposed on a project that embeds relsafe).
function(relsafe_target_warnings target)
  if(RELSAFE_TOP_LEVEL)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
    if(RELSAFE_WERROR)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
endfunction()

# Unity builds (RELSAFE_UNITY_BUILD, on by default): each library, test executable, the CLI and the Python module
# compile their .cpp files in batches, so that the headers they share (Eigen, the relsafe headers, nlohmann/json,
# GoogleTest, RapidCheck) are parsed and their templates instantiated once per batch instead of once per file — the
# largest cut of a build from scratch (docs/performance.md, "Build and CI time"). Names at namespace scope must
# therefore be unique across a target's files, anonymous namespaces included, and a file's `using namespace` reaches
# the files after it in its batch. -DRELSAFE_UNITY_BUILD=OFF (the `debug` preset) compiles file by file: the
# incremental build for development, and the check that every file includes what it uses.
option(RELSAFE_UNITY_BUILD "Compile relsafe's targets as unity builds (batches of source files)" ON)
function(relsafe_unity_build target batch_size)
  if(RELSAFE_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${batch_size})
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      # In a batch every .cpp but the first is an included file, for which GCC warns that a class using a type of
      # the file's anonymous namespace has internal linkage: true of each .cpp compiled alone, so not a defect.
      target_compile_options(${target} PRIVATE -Wno-subobject-linkage)
    endif()
  endif()
endfunction()

# Test executables are not instrumented under RELSAFE_SANITIZE (they are linked with the sanitizer runtimes, so
# the libraries and the CLI they exercise are checked): their own code is assertions, generators and oracles, and
# instrumenting it doubled the sanitized build's compile time and slowed the test oracles several fold.
# -DRELSAFE_SANITIZE_TESTS=ON instruments them too.
option(RELSAFE_SANITIZE_TESTS "Under RELSAFE_SANITIZE, instrument the test executables' own code as well" OFF)
# RELSAFE_TEST_DEBUG_INFO=OFF (the `ci` preset) compiles the test executables' own code with -g0: 13 % less
# compile time per test file; the libraries and the CLI they exercise keep their debug information.
option(RELSAFE_TEST_DEBUG_INFO "Compile the test executables' own code with the build type's debug information" ON)
function(relsafe_test_code target)
  if(RELSAFE_SANITIZE AND NOT RELSAFE_SANITIZE_TESTS)
    target_compile_options(${target} PRIVATE -fno-sanitize=all)
  endif()
  if(NOT RELSAFE_TEST_DEBUG_INFO)
    target_compile_options(${target} PRIVATE -g0)
  endif()
endfunction()

# The command line (relsafe_cli_lib, the relsafe executable) and the Python module's bindings are glue: options,
# file formats, reports and type conversion, no math (cli/CMakeLists.txt). Under RELSAFE_SANITIZE they
# are compiled as the tests' own code is: uninstrumented and at -g0, linked with the sanitizer runtimes. The
# libraries they call stay instrumented, so the math a `cli` or `python` test runs is checked; every heap block,
# the glue's own included, comes from ASan's allocator (double and invalid frees are caught) and is in the leak
# check. Not checked: a bad access or undefined behaviour in the glue's own lines and in the inline library code
# (std::, CLI11, fmt, nlohmann/json) whose copy the linker takes from the glue, as with the tests; the `fuzz`
# preset instruments everything (docs/security.md).
# Instrumented, they were a quarter of the sanitized build's compile time (docs/performance.md, "Build and test
# time (CI)"). -DRELSAFE_SANITIZE_GLUE=ON instruments them too.
option(RELSAFE_SANITIZE_GLUE "Under RELSAFE_SANITIZE, instrument the command line and the Python module as well" OFF)
function(relsafe_glue_code target)
  if(RELSAFE_SANITIZE AND NOT RELSAFE_SANITIZE_GLUE)
    target_compile_options(${target} PRIVATE -fno-sanitize=all -g0)
  endif()
endfunction()

# Maintainer mode for coverage-guided fuzzing (clang only): everything instrumented for libFuzzer, ASan and
# UBSan; tests/fuzz then builds one fuzz_<target> executable per target (docs/security.md, "Fuzzing").
if(RELSAFE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "RELSAFE_FUZZ needs clang (e.g. CXX=clang++-14 or the `fuzz` preset)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(RELSAFE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # An uninstrumented interpreter (python3) that loads the sanitized module needs the runtimes preloaded;
  # CPython's own allocations at exit are not leaks of ours.
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE relsafe_asan_runtime
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so OUTPUT_VARIABLE relsafe_ubsan_runtime
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(RELSAFE_INTERPRETER_SANITIZER_ENV
      "LD_PRELOAD=${relsafe_asan_runtime}:${relsafe_ubsan_runtime}"
      "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1"
      "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
else()
  set(RELSAFE_INTERPRETER_SANITIZER_ENV)
endif()

# Executables that CI starts hundreds of times (the test executables, one process per test, and the relsafe
# command, which the `cli` scripts run hundreds of times) are linked without PIE under RELSAFE_SANITIZE: a sanitized
# PIE carried 0.6-0.9 M relative relocations (the instrumented libraries' globals and their metadata), which the
# dynamic loader applied at every start, about 30 % of a test process's start-up CPU (docs/performance.md, "Build
# and test time (CI)"). The code and its instrumentation are the same; only the load address is fixed.
function(relsafe_sanitized_executable target)
  if(RELSAFE_SANITIZE)
    target_link_options(${target} PRIVATE -no-pie)
  endif()
endfunction()

# relsafe_add_test(NAME name SOURCES a_test.cpp ... LIBS lib ... [LABELS l ...] [COST c])
# One test executable per layer and kind, its tests registered with ctest through gtest_discover_tests, compiled
# as a unity build. A precompiled header (GoogleTest, RapidCheck, Eigen) only when the files are compiled one by one
# (RELSAFE_UNITY_BUILD=OFF): a test file's time is its template instantiation and code generation, not parsing —
# the header saved about 1 s of a 27 s file and cost 8 s per executable to build (docs/performance.md).
function(relsafe_add_test)
  cmake_parse_arguments(T "" "NAME;COST" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main rapidcheck rapidcheck_gtest
                                          relsafe_source_dir)
  if(NOT RELSAFE_UNITY_BUILD)
    target_precompile_headers(${T_NAME} PRIVATE <gtest/gtest.h> <rapidcheck.h> <rapidcheck/gtest.h> <Eigen/Core>
                                                <Eigen/Dense>)
  endif()
  relsafe_target_warnings(${T_NAME})
  relsafe_test_code(${T_NAME})
  relsafe_sanitized_executable(${T_NAME})
  # One batch per test executable (batch size 0: all its files): a test batch spent 5-25 CPU-s parsing and
  # instantiating the headers it shares with the others (GoogleTest, RapidCheck, Eigen, CGAL, the relsafe headers;
  # 24 CPU-s for the includes of tests/certify alone), once per batch (docs/performance.md).
  relsafe_unity_build(${T_NAME} 0)
  # Property tests draw their instances from RELSAFE_RC_SEED, so that a test run is reproducible (and CI
  # does not pass or fail by the draw); configure with -DRELSAFE_RC_SEED= for a new seed each run.
  # RapidCheck prints the seed it used either way, and RC_PARAMS="reproduce=..." replays a failure.
  set(env_props)
  if(NOT RELSAFE_RC_SEED STREQUAL "")
    set(env_props ENVIRONMENT "RC_PARAMS=seed=${RELSAFE_RC_SEED}")
  endif()
  # COST: ctest's order on a tree without timing data yet (a fresh clone), slowest first, so that a long
  # test does not start last and run alone.
  if(T_COST)
    list(APPEND env_props COST ${T_COST})
  endif()
  if(RELSAFE_CTEST_PER_SUITE)
    relsafe_discover_suites(${T_NAME} PROPERTIES LABELS "${T_LABELS}" ${env_props} DISCOVERY_TIMEOUT 120)
  else()
    gtest_discover_tests(${T_NAME} PROPERTIES LABELS "${T_LABELS}" ${env_props} DISCOVERY_TIMEOUT 120)
  endif()
endfunction()

# RELSAFE_CTEST_PER_SUITE=ON (the `ci` preset): one ctest test per GoogleTest test suite, which runs the suite's
# tests in one process (--gtest_filter=Suite.*), instead of one process per test (gtest_discover_tests). Every
# test still runs, with the same sanitizers and RapidCheck seed (a property's cases are drawn from the seed alone,
# not from what ran before it in the process); a failure prints the failing test's name and its output, and
# fails the suite's ctest test. Under the sanitizers a process costs about 0.07 CPU-s to start and leak-check at
# exit, once per suite instead of once per test (docs/performance.md, "Build and test time (CI)").
option(RELSAFE_CTEST_PER_SUITE "Register one ctest test per GoogleTest suite instead of one per test" OFF)
function(relsafe_discover_suites target)
  cmake_parse_arguments(D "" "DISCOVERY_TIMEOUT" "PROPERTIES" ${ARGN})
  set(tests_file "${CMAKE_CURRENT_BINARY_DIR}/${target}_suites.cmake")
  set(include_file "${CMAKE_CURRENT_BINARY_DIR}/${target}_suites_include.cmake")
  add_custom_command(
    TARGET ${target} POST_BUILD
    BYPRODUCTS "${tests_file}"
    COMMAND "${CMAKE_COMMAND}" -D "TEST_TARGET=${target}" -D "TEST_EXECUTABLE=$<TARGET_FILE:${target}>"
            -D "TEST_WORKING_DIR=${CMAKE_CURRENT_BINARY_DIR}" -D "TEST_PROPERTIES=${D_PROPERTIES}"
            -D "CTEST_FILE=${tests_file}" -D "TEST_DISCOVERY_TIMEOUT=${D_DISCOVERY_TIMEOUT}"
            -P "${PROJECT_SOURCE_DIR}/cmake/RelsafeAddSuites.cmake"
    VERBATIM)
  file(WRITE "${include_file}"
       "if(EXISTS \"${tests_file}\")\n  include(\"${tests_file}\")\nelse()\n"
       "  add_test(${target}_NOT_BUILT ${target}_NOT_BUILT)\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${include_file}")
endfunction()
