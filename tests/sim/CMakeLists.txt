# relsafe::sim: parameter and scenario files (validation messages), UWB logs and replay, NEES
# consistency, the statistics header, the neighbour grid, the N-robot simulator; the thesis scenarios in closed loop (label `scenario`).
relsafe_add_test(NAME sim_unit_tests LABELS unit LIBS relsafe::sim fmt::fmt SOURCES
  between_samples_test.cpp
  consistency_test.cpp
  estimator_options_test.cpp
  input_text_test.cpp
  neighbour_grid_test.cpp
  robot_workers_test.cpp
  parameter_schema_test.cpp
  params_test.cpp
  replay_test.cpp
  uwb_log_test.cpp
  statistics_test.cpp
  swarm_simulation_test.cpp
  synthetic_log_test.cpp)
# COST: with one ctest test per suite (the `ci` preset), a fresh tree starts these suites before the short unit
# suites: the twin scenarios take about 12 s under the sanitizers.
relsafe_add_test(NAME sim_scenario_tests LABELS scenario COST 2 LIBS relsafe::sim SOURCES
  thesis_scenarios_test.cpp
  twin_simulation_test.cpp)
