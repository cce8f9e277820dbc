# Fuzz targets of the input readers (fuzz_targets.hpp): the parameter-set parser, the scenario loader, the
# layout parser (verify) and the command line (cli). fuzz_tests (label `unit`) replays the corpus and runs a
# seeded mutation loop for a bounded time, so CI runs them under ASan + UBSan; RELSAFE_FUZZ=ON (clang)
# builds one coverage-guided libFuzzer executable per target (docs/security.md, "Fuzzing").
set(fuzz_sources sim_targets.cpp)
set(fuzz_libs relsafe::sim)
set(fuzz_defs)
set(fuzz_names parameter_set scenario)
if(RELSAFE_BUILD_VERIFY)
  list(APPEND fuzz_sources verify_targets.cpp)
  list(APPEND fuzz_libs relsafe::verify)
  list(APPEND fuzz_defs RELSAFE_FUZZ_VERIFY)
  list(APPEND fuzz_names layout)
endif()
if(TARGET relsafe_cli_lib)
  list(APPEND fuzz_sources cli_targets.cpp)
  list(APPEND fuzz_libs relsafe_cli_lib)
  list(APPEND fuzz_defs RELSAFE_FUZZ_CLI)
  list(APPEND fuzz_names cli)
endif()

# The mutation time per target when RELSAFE_FUZZ_SECONDS is not set in the environment (the `ci` preset: 5 s).
set(RELSAFE_FUZZ_SECONDS "15" CACHE STRING "Seconds of seeded mutation per target in fuzz_tests (a smoke run; docs/security.md)")
# COST: each target mutates for RELSAFE_FUZZ_SECONDS, so a fresh build tree starts them before the short unit tests
relsafe_add_test(NAME fuzz_tests LABELS unit COST 5 LIBS ${fuzz_libs} SOURCES fuzz_driver_test.cpp ${fuzz_sources})
target_compile_definitions(fuzz_tests PRIVATE ${fuzz_defs} RELSAFE_FUZZ_DEFAULT_SECONDS=${RELSAFE_FUZZ_SECONDS})

if(RELSAFE_FUZZ)
  foreach(t ${fuzz_names})
    add_executable(fuzz_${t} libfuzzer_main.cpp ${fuzz_sources})
    target_compile_definitions(fuzz_${t} PRIVATE RELSAFE_FUZZ_TARGET=${t})
    target_link_libraries(fuzz_${t} PRIVATE ${fuzz_libs})
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    relsafe_target_warnings(fuzz_${t})
  endforeach()
endif()
