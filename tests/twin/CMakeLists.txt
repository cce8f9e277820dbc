# Trust in the estimate (docs/trust.md): the mirror twin (exactly, in CGAL rationals), the twin-aware
# estimator, the multi-half-plane QP and filter, NEES consistency, and the closed-loop scenarios.
find_package(CGAL 5.5 REQUIRED)
relsafe_add_test(NAME twin_exact_test SOURCES twin_exact_test.cpp LIBS relsafe::core CGAL::CGAL LABELS unit)
relsafe_add_test(NAME twin_test SOURCES mirror_twin_test.cpp LIBS relsafe::core LABELS unit)
relsafe_add_test(NAME twin_ekf_test SOURCES twin_ekf_test.cpp LIBS relsafe::core LABELS unit)
relsafe_add_test(NAME twin_multi_qp_test SOURCES multi_qp_test.cpp LIBS relsafe::core LABELS unit)
relsafe_add_test(NAME twin_filter_test SOURCES hypotheses_filter_test.cpp LIBS relsafe::core LABELS unit)
relsafe_add_test(NAME twin_consistency_test SOURCES consistency_test.cpp LIBS relsafe::core LABELS unit)
relsafe_add_test(NAME twin_alloc_test SOURCES twin_alloc_test.cpp LIBS relsafe::core LABELS unit)
relsafe_add_test(NAME twin_simulation_test SOURCES twin_simulation_test.cpp LIBS relsafe::core LABELS scenario)
if(RELSAFE_BUILD_VERIFY)
  relsafe_add_test(NAME twin_maps_test SOURCES twin_maps_test.cpp LIBS relsafe::verify LABELS unit)
endif()
if(RELSAFE_BUILD_CLI)
  add_test(NAME twin_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/../cli/twin_cli_test.sh $<TARGET_FILE:relsafe>
                                 ${PROJECT_SOURCE_DIR})
  set_tests_properties(twin_cli PROPERTIES LABELS cli TIMEOUT 300)
endif()
