cmake_minimum_required(VERSION 3.25)
project(relsafe VERSION 0.1.0
        DESCRIPTION "Decentralized CBF safety filters under relative state estimation"
        LANGUAGES CXX)

set(RELSAFE_TOP_LEVEL OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(RELSAFE_TOP_LEVEL ON)
endif()

# Optional parts default to ON only when relsafe is the top-level project; a parent project that embeds it
# with add_subdirectory gets relsafe::core and relsafe::sim and opts into the rest.
option(RELSAFE_BUILD_VERIFY "Build the analysis layers relsafe::verify and relsafe::certify (need CGAL, NLopt, Ipopt)"
       ${RELSAFE_TOP_LEVEL})
option(RELSAFE_BUILD_CLI "Build the relsafe command-line tool (needs RELSAFE_BUILD_VERIFY)" ${RELSAFE_TOP_LEVEL})
option(RELSAFE_BUILD_TESTS "Build the test suite" ${RELSAFE_TOP_LEVEL})
option(RELSAFE_BUILD_BENCH "Build the Google Benchmark suites" OFF)
option(RELSAFE_WERROR "Treat warnings as errors (-Wall -Wextra -Wpedantic -Wshadow -Werror)" OFF)
option(RELSAFE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(RELSAFE_FUZZ "Build the libFuzzer executables of tests/fuzz (clang; instruments everything for libFuzzer + ASan + UBSan)" OFF)
set(RELSAFE_RC_SEED "20261214" CACHE STRING
    "RapidCheck seed of the property tests run by ctest (the same instances every run); empty: a new seed each run")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(RELSAFE_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
if(RELSAFE_BUILD_CLI AND NOT RELSAFE_BUILD_VERIFY)
  message(FATAL_ERROR "RELSAFE_BUILD_CLI needs RELSAFE_BUILD_VERIFY (the CLI has every command)")
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(RelsafeHelpers)
include(GNUInstallDirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)

# The Python module (python/, docs/python.md) defaults to ON when pybind11 and Python's development files are
# found; it links the static libraries into a shared module, so python/ compiles them position-independent.
set(relsafe_python_default OFF)
if(RELSAFE_TOP_LEVEL AND RELSAFE_BUILD_VERIFY)
  find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
  if(Python3_Development.Module_FOUND)
    find_package(pybind11 2.10 CONFIG QUIET)
    if(pybind11_FOUND)
      set(relsafe_python_default ON)
    endif()
  endif()
endif()
option(RELSAFE_BUILD_PYTHON "Build the Python module relsafe (needs RELSAFE_BUILD_VERIFY, pybind11, Python 3)"
       ${relsafe_python_default})
if(RELSAFE_BUILD_PYTHON)
  if(NOT RELSAFE_BUILD_VERIFY)
    message(FATAL_ERROR "RELSAFE_BUILD_PYTHON needs RELSAFE_BUILD_VERIFY (the module has every layer)")
  endif()
endif()

add_subdirectory(core)
if(RELSAFE_BUILD_VERIFY)
  include(cmake/RelsafeGMP.cmake)  # GMP::gmp, GMP::gmpxx for relsafe::proofcheck, visible to every directory below
  add_subdirectory(verify)
  add_subdirectory(certify)
endif()
if(RELSAFE_BUILD_CLI)
  add_subdirectory(cli)
endif()
if(RELSAFE_BUILD_TESTS OR RELSAFE_BUILD_BENCH)
  # The source tree's root for tests and benchmarks that read the bundled examples, compiled into this one file
  # only: a path in every test's compile command would make each checkout of the tree miss the compiler cache.
  add_library(relsafe_source_dir STATIC tests/support/source_dir.cpp)
  target_compile_definitions(relsafe_source_dir PRIVATE RELSAFE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(relsafe_source_dir PUBLIC ${PROJECT_SOURCE_DIR}/tests/support)
  relsafe_target_warnings(relsafe_source_dir)
  relsafe_test_code(relsafe_source_dir)
endif()
if(RELSAFE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RELSAFE_BUILD_PYTHON)
  add_subdirectory(python)  # after tests/: its pytest suite is a ctest test
endif()
if(RELSAFE_TOP_LEVEL)
  add_subdirectory(examples)
endif()
if(RELSAFE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# ---- install / export: find_package(relsafe) from another CMake project ----
include(CMakePackageConfigHelpers)
install(EXPORT relsafeTargets NAMESPACE relsafe:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/relsafe)
configure_package_config_file(cmake/relsafeConfig.cmake.in
  ${PROJECT_BINARY_DIR}/relsafeConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/relsafe)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/relsafeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/relsafeConfig.cmake ${PROJECT_BINARY_DIR}/relsafeConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/relsafe)
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/relsafe/examples)
