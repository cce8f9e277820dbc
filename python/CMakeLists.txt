# The Python module `relsafe` (docs/python.md): pybind11 bindings over the libraries, one source per layer,
# and the pure-Python parts (the package, the Robotarium-compatible factory, the type stubs). The build tree
# holds an importable package in ${CMAKE_CURRENT_BINARY_DIR}/relsafe (PYTHONPATH=<build>/python).
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 REQUIRED CONFIG)

# The static libraries go into a shared module: position-independent code (only these targets, so that the
# executables, tests and benchmarks keep their usual flags).
set_target_properties(relsafe_core relsafe_sim relsafe_verify relsafe_certify PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(relsafe_python_package ${CMAKE_CURRENT_BINARY_DIR}/relsafe)
pybind11_add_module(_relsafe
  src/module.cpp
  src/core_bindings.cpp
  src/sim_bindings.cpp
  src/verify_bindings.cpp
  src/certify_bindings.cpp)
target_link_libraries(_relsafe PRIVATE relsafe::certify relsafe::verify relsafe::sim nlohmann_json::nlohmann_json)
set_target_properties(_relsafe PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${relsafe_python_package})
relsafe_target_warnings(_relsafe)
relsafe_glue_code(_relsafe)  # uninstrumented under the `ci` preset (cmake/RelsafeHelpers.cmake)
relsafe_unity_build(_relsafe 3)
if(RELSAFE_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 inlines pybind11's Eigen casters across the batch and then warns that a fixed-size Eigen vector it has
  # just default-constructed "may be used uninitialized" in its own copy (Eigen/src/Core/PlainObjectBase.h): a
  # false positive of the flow analysis, not of our code, which compiles clean file by file.
  target_compile_options(_relsafe PRIVATE -Wno-maybe-uninitialized)
endif()

# The pure-Python files next to the module, so that the build tree is an importable package.
set(relsafe_python_files __init__.py robotarium.py __init__.pyi robotarium.pyi _relsafe.pyi py.typed)
foreach(f ${relsafe_python_files})
  configure_file(relsafe/${f} ${relsafe_python_package}/${f} COPYONLY)
endforeach()

# Installed where the interpreter finds it: <prefix>/lib/python3.X/dist-packages on Debian (with the default prefix
# /usr/local, a directory on the sys.path of Debian's python3), site-packages elsewhere. scripts/quickstart.sh
# installs this component; `cmake --install <build> --component python`.
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import sysconfig; print('dist-packages' if 'dist-packages' in sysconfig.get_path('purelib') else 'site-packages')"
                OUTPUT_VARIABLE relsafe_site_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
set(RELSAFE_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${relsafe_site_dir}"
    CACHE STRING "Where the Python package relsafe is installed (relative: under CMAKE_INSTALL_PREFIX)")
install(TARGETS _relsafe LIBRARY DESTINATION ${RELSAFE_PYTHON_INSTALL_DIR}/relsafe COMPONENT python)
foreach(f ${relsafe_python_files})
  install(FILES ${relsafe_python_package}/${f} DESTINATION ${RELSAFE_PYTHON_INSTALL_DIR}/relsafe COMPONENT python)
endforeach()

# The pytest suite (python/tests) against the module of this build tree, in ctest (label `python`).
if(RELSAFE_BUILD_TESTS)
  add_test(NAME python_tests
           COMMAND ${Python3_EXECUTABLE} -m pytest ${CMAKE_CURRENT_SOURCE_DIR}/tests -q -p no:cacheprovider
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  # COST: its seconds under the `ci` preset, so that a fresh build tree (no cost data) does not end on it
  set_tests_properties(python_tests PROPERTIES LABELS python TIMEOUT 300 COST 12
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};RELSAFE_SOURCE_DIR=${PROJECT_SOURCE_DIR};RELSAFE_CLI=$<$<TARGET_EXISTS:relsafe>:$<TARGET_FILE:relsafe>>;PYTHONDONTWRITEBYTECODE=1;${RELSAFE_INTERPRETER_SANITIZER_ENV}")
endif()
