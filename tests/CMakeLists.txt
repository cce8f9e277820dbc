# Tests mirror the layers: one GoogleTest + RapidCheck executable per layer and kind (label `unit`: fast,
# run under ASan + UBSan in CI; `scenario`: thesis regressions in closed loop; `proof`: heavier proofs),
# the end-to-end tests of the command line (tests/cli, label `cli`) and of the installed package, and the
# fuzz targets of the input readers (tests/fuzz, label `unit`).
find_package(GTest REQUIRED)
find_package(rapidcheck REQUIRED)
include(GoogleTest)
add_subdirectory(core)
add_subdirectory(sim)
if(RELSAFE_BUILD_VERIFY)
  add_subdirectory(verify)
  add_subdirectory(certify)
endif()
if(RELSAFE_BUILD_CLI)
  add_subdirectory(cli)
endif()
add_subdirectory(fuzz)
add_subdirectory(install)
