#include "relsafe/sim/summary_json.hpp"

#include <cmath>

#include "relsafe/version.hpp"

namespace relsafe {

nlohmann::json run_summary_json(const RunSummary& s, int run_index) {
  nlohmann::json j;
  j["run"] = run_index;
  j["seed"] = s.seed;
  j["steps"] = s.steps;
  j["min_distance"] = s.min_distance;
  j["min_distance_time"] = s.min_distance_time;
  j["collision_steps"] = s.collision_steps;
  // between samples (docs/simulate.md): null when the run has no held step
  j["min_distance_between_samples"] = std::isfinite(s.min_distance_between_samples)
                                          ? nlohmann::json(s.min_distance_between_samples)
                                          : nlohmann::json(nullptr);
  j["min_distance_between_samples_exact"] = s.between_samples_exact;
  j["collision_steps_between_samples"] = s.collision_steps_between_samples;
  j["infeasible_steps"] = s.infeasible_steps;
  j["active_steps"] = s.active_steps;
  j["reached_goal"] = s.reached_goal;
  j["final_goal_error"] = s.final_goal_error;
  nlohmann::json est = nlohmann::json::array();
  for (std::size_t i = 0; i < s.estimation.size(); ++i) {
    const EstimationStats& e = s.estimation[i];
    est.push_back({{"robot", i + 1},
                   {"position_error_mean", e.mean},
                   {"position_error_rms", e.rms},
                   {"position_error_max", e.max},
                   {"position_error_p95", e.p95},
                   {"heading_error_rms", e.heading_rms},
                   {"nees_mean", e.nees_mean},
                   {"near_position_error_max", e.near_max},
                   {"near_position_error_p95", e.near_p95}});
  }
  j["estimation"] = est;
  j["trust"] = {{"wrong_basin_steps", s.wrong_basin_steps},
                {"wrong_basin_near_steps", s.wrong_basin_near_steps},
                {"first_wrong_basin_time", s.first_wrong_basin_time},
                {"unresolved_steps", s.unresolved_steps},
                {"twin_switches", s.twin_switches},
                {"checked_steps", s.checked_steps},
                {"true_violation_steps", s.true_violation_steps},
                {"c1_violation_steps", s.c1_violation_steps},
                {"moments_below_set_steps", s.moments_below_set_steps}};
  // Swarm metrics (docs/simulate.md, "Swarm metrics"); robots numbered from 1.
  nlohmann::json deadlocked = nlohmann::json::array();
  for (std::size_t i = 0; i < s.deadlock_time.size(); ++i)
    if (s.deadlock_time[i] >= 0.0) deadlocked.push_back({{"robot", i + 1}, {"since", s.deadlock_time[i]}});
  j["swarm"] = {{"robots", s.robots},
                {"pairs", s.pair_min_distance.size()},
                {"collision_pairs", s.collision_pairs},
                {"robots_at_goal", s.robots_at_goal},
                {"deadlocked_robots", s.deadlocked_robots},
                {"deadlocks", deadlocked},
                {"over_capacity_steps", s.over_capacity_steps}};
  return j;
}

nlohmann::json nees_json(const NeesConsistency& n) {
  return {{"dof", n.dof},
          {"samples_per_step", n.samples},
          {"steps", n.steps},
          {"confidence", n.confidence},
          {"band", {n.band_lo, n.band_hi}},
          {"mean", n.mean},
          {"median", n.median},
          {"chi2_median", n.chi2_median},
          {"fraction_in_band", n.fraction_in_band},
          {"fraction_above_band", n.fraction_above_band},
          {"fraction_below_band", n.fraction_below_band}};
}

nlohmann::json violation_json(const CampaignSummary& t) {
  const double n = t.checked_steps > 0 ? static_cast<double>(t.checked_steps) : 1.0;
  return {{"checked_steps", t.checked_steps},
          {"true_violation_steps", t.true_violation_steps},
          {"c1_violation_steps", t.c1_violation_steps},
          {"true_violation_rate", t.checked_steps > 0 ? t.true_violation_steps / n : 0.0},
          {"c1_violation_rate", t.checked_steps > 0 ? t.c1_violation_steps / n : 0.0},
          {"nominal_rate", t.nominal_violation_rate},
          {"calibrated_moment_inflation", calibrated_moment_inflation(t.moments)}};
}

nlohmann::json campaign_totals_json(const CampaignSummary& t) {
  return {{"runs", t.runs},
          {"runs_with_collision", t.runs_with_collision},
          {"collision_steps", t.collision_steps},
          {"runs_with_infeasible", t.runs_with_infeasible},
          {"infeasible_steps", t.infeasible_steps},
          {"runs_reached_goal", t.runs_reached_goal},
          {"min_distance", t.min_distance},
          {"mean_min_distance", t.mean_min_distance},
          {"min_distance_between_samples", std::isfinite(t.min_distance_between_samples)
                                               ? nlohmann::json(t.min_distance_between_samples)
                                               : nlohmann::json(nullptr)},
          {"collision_steps_between_samples", t.collision_steps_between_samples},
          {"max_position_error", t.max_pos_error},
          {"max_near_position_error", t.max_near_pos_error},
          {"mean_p95_position_error", t.mean_p95_pos_error},
          {"mean_nees", t.mean_nees},
          {"runs_with_wrong_basin", t.runs_with_wrong_basin},
          {"wrong_basin_steps", t.wrong_basin_steps},
          {"wrong_basin_near_steps", t.wrong_basin_near_steps},
          {"unresolved_steps", t.unresolved_steps},
          {"twin_switches", t.twin_switches},
          {"robots", t.robots},
          {"collision_pairs", t.collision_pairs},
          {"robots_at_goal", t.robots_at_goal},
          {"runs_with_deadlock", t.runs_with_deadlock},
          {"deadlocked_robots", t.deadlocked_robots},
          {"over_capacity_steps", t.over_capacity_steps},
          {"moments_below_set_steps", t.moments_below_set_steps},
          {"nees", nees_json(t.nees)},
          {"violation", violation_json(t)}};
}

nlohmann::json simulation_summary_json(const std::string& scenario_file, const std::vector<std::string>& overrides,
                                       const Scenario& first) {
  nlohmann::json j;
  j["tool"] = "relsafe";
  j["version"] = kVersion;
  j["command"] = "simulate";
  j["scenario"] = {{"file", scenario_file}, {"name", first.name}, {"description", first.description}};
  j["parameter_set"] = {{"name", first.params.name}, {"file", first.params.source}};
  j["overrides"] = overrides;
  j["seed"] = first.seed;
  j["runs"] = first.runs;
  j["collision_distance"] = 2.0 * first.params.R;
  j["robots"] = robot_count(first);
  j["robot_numbering"] = "robots are numbered from 1 in files and figures (robot i is index i - 1 in the library)";
  j["run_seed_rule"] = "run k uses relsafe::run_seed(seed, k) (splitmix64-derived xoshiro256** streams)";
  j["variants"] = nlohmann::json::array();
  return j;
}

nlohmann::json variant_summary_json(const std::string& name, const Scenario& sc, const CampaignSummary& totals,
                                    int series, const std::vector<nlohmann::json>& runs) {
  return {{"name", name},
          {"filter", family_name(sc.filter.family)},
          {"estimator", estimator_kind_name(sc.estimator.kind)},
          {"estimator_beta", sc.estimator.ekf.beta},
          {"moment_inflation", sc.filter.moment_inflation},
          {"gamma", sc.params.gamma},
          {"totals", campaign_totals_json(totals)},
          {"series", series},
          {"runs", runs}};
}

namespace {
nlohmann::json number_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }
}  // namespace

namespace {
nlohmann::json accuracy_json(const AccuracyReport& a) {
  return {{"rows", a.rows},
          {"position_rmse", number_or_null(a.position_rmse)},
          {"heading_rmse", number_or_null(a.heading_rmse)},
          {"nees_mean", number_or_null(a.nees_mean)},
          {"nees_band95", {number_or_null(a.nees_band_lo), number_or_null(a.nees_band_hi)}}};
}

nlohmann::json residual_json(const ResidualStats& r) {
  return {{"samples", r.samples},
          {"mean_before", number_or_null(r.mean_before)},
          {"rms_before", number_or_null(r.rms_before)},
          {"mean_after", number_or_null(r.mean_after)},
          {"rms_after", number_or_null(r.rms_after)}};
}

nlohmann::json optional_json(const std::optional<double>& x) {
  return x ? number_or_null(*x) : nlohmann::json(nullptr);
}

}  // namespace

nlohmann::json replay_report_json(const ReplayReport& rep, const ReplayOptions& ro) {
  nlohmann::json j;
  j["view"] = rep.view;
  j["rows"] = rep.rows;
  j["duration"] = rep.duration;
  j["burn_in_rows"] = rep.burn_in_rows;
  j["ground_truth_rows"] = rep.truth_rows;
  j["position_rmse"] = number_or_null(rep.position_rmse);
  j["heading_rmse"] = number_or_null(rep.heading_rmse);
  j["nees"] = {{"mean", number_or_null(rep.nees_mean)},
               {"band95", {number_or_null(rep.nees_band_lo), number_or_null(rep.nees_band_hi)}},
               {"dof", 3}};
  j["error_bound"] = {{"max", number_or_null(rep.error_max)},
                      {"p50", number_or_null(rep.error_p50)},
                      {"p95", number_or_null(rep.error_p95)},
                      {"p99", number_or_null(rep.error_p99)}};
  j["error_bound_quantiles"] =
      rep.error_quantiles_exact ? "exact" : "histogram, at most 0.39 % above (docs/statistics.md)";
  j["error_moments"] = {{"mean", number_or_null(rep.error_mean)},
                        {"mean_square", number_or_null(rep.error_mean_square)}};
  j["error_sample"] = {{"stride_rows", rep.error_sample_stride}, {"values", rep.error_sample}};
  j["closest_approach"] = {{"t", number_or_null(rep.closest_t)},
                           {"true_distance", number_or_null(rep.closest_true)},
                           {"estimated_distance", number_or_null(rep.closest_estimated)},
                           {"min_estimated_distance", number_or_null(rep.min_estimated)}};
  j["wrong_basin_steps"] = rep.layout_has_twin ? nlohmann::json(rep.wrong_basin_steps) : nlohmann::json(nullptr);
  j["layout_has_twin"] = rep.layout_has_twin;
  j["rejected_measurements"] = rep.rejected;
  nlohmann::json lock = nlohmann::json::array();
  for (const auto& e : rep.lockouts)
    lock.push_back({{"t", e.t},
                    {"rejected_fraction", e.rejected_fraction},
                    {"error_before", number_or_null(e.error_before)},
                    {"error_after", number_or_null(e.error_after)},
                    {"recovery", ro.lockout_recovery == LockoutRecovery::none ? "none"
                                 : e.reinitialised                            ? "reinit"
                                                                              : "inflate"}});
  j["gate_lockouts"] = lock;
  if (rep.calibrated) {
    j["calibration"] = {{"rows", rep.calibration_rows},
                        {"common_mode_variance", number_or_null(rep.common_mode_variance)},
                        {"in_sample", accuracy_json(rep.in_sample)},
                        {"out_of_sample", accuracy_json(rep.out_of_sample)}};
  }
  nlohmann::json pairs = nlohmann::json::array();
  for (const auto& p : rep.pairs) {
    nlohmann::json pj = {{"pair", p.name},
                         {"measured", p.measured},
                         {"used", p.used},
                         {"rejected", p.rejected},
                         {"negative", p.negative},
                         {"bias", p.bias},
                         {"bias_slope", p.bias_slope},
                         {"bias_samples", p.bias_samples},
                         {"innovation_mean", p.innovation_mean},
                         {"innovation_rms", p.innovation_rms},
                         {"truth_residual_mean", optional_json(p.truth_residual_mean)},
                         {"truth_residual_std", optional_json(p.truth_residual_std)}};
    if (rep.calibrated) {
      pj["noise_variance"] = number_or_null(p.noise_variance);
      pj["in_sample"] = residual_json(p.in_sample);
      pj["out_of_sample"] = residual_json(p.out_of_sample);
    }
    pairs.push_back(pj);
  }
  j["pairs"] = pairs;
  nlohmann::json fams = nlohmann::json::array();
  for (const auto& f : rep.families) {
    nlohmann::json fj = {{"family", family_name(f.family)},
                         {"active_steps", f.active_steps},
                         {"infeasible_steps", f.infeasible_steps},
                         {"true_violation_steps", f.true_violation_steps},
                         {"max_constraint_value", number_or_null(f.max_constraint_value)}};
    if (rep.unicycle_offset > 0.0)
      fj["unicycle"] = {{"turn_limited_steps", f.turn_limited_steps},
                        {"reversal_steps", f.reversal_steps},
                        {"max_abs_omega", f.max_abs_omega},
                        {"max_abs_forward_speed", f.max_abs_forward}};
    fams.push_back(fj);
  }
  j["families"] = fams;
  if (rep.unicycle_offset > 0.0)
    j["unicycle"] = {{"offset", rep.unicycle_offset},
                     {"turn_rate_limit", number_or_null(rep.turn_rate_limit)},
                     {"lateral_speed_rms", number_or_null(rep.lateral_speed_rms)},
                     {"forward_speed_rms", number_or_null(rep.forward_speed_rms)},
                     {"lateral_velocity_suspect", rep.lateral_velocity_suspect}};
  return j;
}

nlohmann::json replay_robots_json(const ReplayOptions& ro, bool offset_from_option) {
  if (!(ro.unicycle_offset > 0.0)) return {{"model", "holonomic"}};
  return {{"model", "unicycle"},
          {"offset", ro.unicycle_offset},
          {"offset_source", offset_from_option ? "option" : "the log's '# unicycle:' line"}};
}

nlohmann::json replay_estimator_json(const ReplayOptions& ro) {
  return {{"Q", ro.ekf.Q(0, 0)}, {"V", ro.ekf.range_variance},  {"P0", ro.P0(0, 0)},
          {"beta", ro.ekf.beta}, {"gate_sigma", ro.gate_sigma}, {"bias", bias_calibration_name(ro.calibrate_bias)}};
}

std::string variant_name(const Scenario& sc) {
  return sc.variant.empty() ? std::string(family_name(sc.filter.family)) : sc.variant;
}

}  // namespace relsafe
