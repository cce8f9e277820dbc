// `relsafe replay`: run a recorded UWB log through robot 1's EKF and every filter family, and report
// how good the estimate is (RMSE, NEES, the empirical error bound γ) — docs/replay.md.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>
#include <vector>

#include "commands.hpp"
#include "option_parsing.hpp"
#include "output_dir.hpp"
#include "plot.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/replay.hpp"
#include "relsafe/sim/summary_json.hpp"
#include "streamed_file.hpp"
#include "relsafe/version.hpp"

namespace fs = std::filesystem;

namespace relsafe::cli {
namespace {

struct ReplayCliOptions {
  std::string log, params, out = "out/replay", init, calibrate, families = "cor1,prop1,prop2,thm5,thm6";
  std::string estimator = "ekf", ekf, view = "1", bias_model = "constant", range_std = "use", recovery = "reinit";
  double gate = 0.0, burn_in = 0.0, lockout_fraction = 0.3;
  int lockout_window = 20;
  bool calibrate_noise = false;
  std::optional<double> Q, V, P0, beta, unicycle;
  double activation = 2.0;
  bool plots = true, quiet = false;
};

std::string csv_header(const ReplayReport& rep, const ReplayOptions& o) {
  std::string out = "t,p12x_hat,p12y_hat,psi12_hat,sigma_x,sigma_y,sigma_psi,p12x,p12y,psi12,err,heading_err,nees";
  for (const auto& p : rep.pairs) out += ",innov_" + p.name.substr(6) + ",rejected_" + p.name.substr(6);
  for (Family f : o.families) {
    const std::string n(family_name(f));
    out += fmt::format(",{0}_vx,{0}_vy,{0}_constraint,{0}_active,{0}_infeasible,{0}_true_violation", n);
    if (o.unicycle_offset > 0.0) out += fmt::format(",{0}_v,{0}_omega", n);
  }
  return out + "\n";
}

std::string csv_row(const ReplayStep& s, bool unicycle) {
  CsvLine c;
  c.finite_or_empty(s.t);
  for (int i = 0; i < 3; ++i) c.finite_or_empty(s.x_hat(i));
  for (int i = 0; i < 3; ++i) c.finite_or_empty(std::sqrt(std::max(s.P(i, i), 0.0)));
  for (int i = 0; i < 3; ++i) c.finite_or_empty(s.truth ? (*s.truth)(i) : NAN);
  c.finite_or_empty(s.pos_error).finite_or_empty(s.heading_error).finite_or_empty(s.nees);
  for (Eigen::Index k = 0; k < s.innovation.size(); ++k) c.finite_or_empty(s.innovation(k)).integer(s.rejected(k));
  for (const auto& f : s.family) {
    c.finite_or_empty(f.v.x())
        .finite_or_empty(f.v.y())
        .finite_or_empty(f.constraint_value)
        .integer(f.active)
        .integer(f.infeasible)
        .integer(f.true_violation);
    if (unicycle) c.finite_or_empty(f.unicycle.v).finite_or_empty(f.unicycle.omega);
  }
  return c.take();
}

/// Writes replay.csv row by row and keeps every `stride`-th row for the figures, doubling the stride
/// whenever more than kMaxPlotRows rows are kept (so at most kMaxPlotRows, evenly spaced).
class ReplayFiles final : public ReplayStepSink {
 public:
  static constexpr std::size_t kMaxPlotRows = 20000;
  ReplayFiles(const fs::path& dir, const ReplayOptions& o, const std::string& name)
      : o_(o), name_(name), csv_(dir / name) {}
  void begin(const ReplayReport& rep) override {
    header_ = csv_header(rep, o_);
    csv_.write(header_);
  }
  void step(const ReplayStep& s) override {
    std::string line = csv_row(s, o_.unicycle_offset > 0.0);
    csv_.write(line);
    if (rows_ % stride_ == 0) {
      kept_.emplace_back(rows_, std::move(line));
      if (kept_.size() > kMaxPlotRows) {
        stride_ *= 2;
        std::erase_if(kept_, [&](const auto& r) { return r.first % stride_ != 0; });
      }
    }
    ++rows_;
  }
  /// Closes replay.csv; writes replay_plot.csv when the rows were decimated. Returns the file the
  /// figures read.
  std::string finish(const fs::path& dir) {
    csv_.close();
    if (stride_ == 1) return name_;
    StreamedFile plot(dir / "replay_plot.csv");
    plot.write(header_);
    for (const auto& r : kept_) plot.write(r.second);
    plot.close();
    return "replay_plot.csv";
  }
  long long stride() const { return stride_; }
  std::size_t plotted() const { return kept_.size(); }

 private:
  const ReplayOptions& o_;
  std::string name_;
  StreamedFile csv_;
  std::string header_;
  long long rows_ = 0, stride_ = 1;
  std::vector<std::pair<long long, std::string>> kept_;
};

nlohmann::json number_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

std::vector<std::string> figures(const fs::path& dir, const ReplayReport& rep, const ReplayCliOptions& o,
                                 const std::string& csv) {
  std::vector<std::string> made;
  const bool truth = rep.has_truth;
  const std::string file = gp_quote(csv);
  {
    std::ostringstream g;
    g << "set size ratio -1\nset xlabel 'x in robot 1 frame [m]'\nset ylabel 'y in robot 1 frame [m]'\n";
    g << fmt::format("set title {} noenhanced\n",
                     gp_quote("relative position of robot 2 in robot 1's frame: " + o.log));
    g << "plot " << file << " skip 1 using 2:3 with lines lw 2 lc rgb '#d62728' title 'estimate'";
    if (truth) g << ", '' skip 1 using 8:9 with lines lw 2 lc rgb 'black' title 'ground truth'";
    g << "\n";
    if (render_gnuplot(dir, "relative_trajectory", g.str(), 800, 700)) made.push_back("relative_trajectory.png");
  }
  if (truth) {
    std::ostringstream g;
    g << "set multiplot layout 2,1\nset xlabel 't [s]'\nset key top right\n";
    g << "set ylabel '|e| [m]'\nset title 'position error and 3 (sigma_x^2 + sigma_y^2)^{1/2}'\n";
    g << "plot " << file
      << " skip 1 using 1:11 with lines lw 2 lc rgb '#1f77b4' title '|e|', "
         "'' skip 1 using 1:(3*sqrt($5**2+$6**2)) with lines dt 2 lc rgb 'black' title '3{/Symbol s}'\n";
    g << "set ylabel 'heading error [rad]'\nset title 'heading error with {/Symbol \\261}3{/Symbol s}_{/Symbol y}'\n";
    g << "plot " << file
      << " skip 1 using 1:12 with lines lw 2 lc rgb '#1f77b4' title 'e_{/Symbol y}', "
         "'' skip 1 using 1:(3*$7) with lines dt 2 lc rgb 'black' title '+3{/Symbol s}', "
         "'' skip 1 using 1:(-3*$7) with lines dt 2 lc rgb 'black' notitle\n";
    g << "unset multiplot\n";
    if (render_gnuplot(dir, "errors", g.str(), 1000, 800)) made.push_back("errors.png");
  }
  {
    // One panel per tag pair: innovations used (line) and gated out (crosses).
    std::ostringstream g;
    const int n = static_cast<int>(rep.pairs.size());
    const int cols = n > 1 ? 2 : 1, rows = (n + cols - 1) / cols;
    g << "set xlabel 't [s]'\nset ylabel 'innovation [m]'\nset key top right\n";
    g << fmt::format("set multiplot layout {},{} title 'range innovations per tag pair'\n", rows, cols);
    for (int k = 0; k < n; ++k) {
      const int col = 14 + 2 * k;
      const std::string& name = rep.pairs[static_cast<std::size_t>(k)].name;
      g << fmt::format("set title {} noenhanced\n", gp_quote("tag pair " + name.substr(6, 1) + "-" + name.substr(8)));
      g << fmt::format(
          "plot {2} skip 1 using 1:(${1}==0 ? ${0} : 1/0) with points pt 7 ps 0.3 "
          "lc rgb '#1f77b4' title 'used', '' skip 1 using 1:(${1}==1 ? ${0} : 1/0) with points pt 2 "
          "ps 0.6 lc rgb '#d62728' title 'rejected'\n",
          col, col + 1, file);
    }
    g << "unset multiplot\n";
    if (render_gnuplot(dir, "residuals", g.str(), 1100, 300 * rows + 100)) made.push_back("residuals.png");
  }
  return made;
}

ReplayOptions replay_options(const ReplayCliOptions& o) {
  ReplayOptions ro;
  if (o.Q) require_finite("--Q", *o.Q, 0.0, false, "a velocity-noise variance");
  if (o.V) require_finite("--V", *o.V, 0.0, true, "a range variance");
  if (o.P0) require_finite("--P0", *o.P0, 0.0, true, "a prior variance");
  if (o.beta) require_finite("--beta", *o.beta, 0.0, false, "the DEKF beta");
  require_finite("--gate", o.gate, 0.0, false, "a number of standard deviations, 0 for no gate");
  require_finite("--activation-range", o.activation, 0.0, false, "a range in m");
  if (!o.init.empty()) {
    const std::vector<double> x =
        parse_number_list(o.init, "--init", "'x,y,psi' (the prior relative state: m, m, rad)", {3}, -1e4, 1e4);
    ro.init = RelState(x[0], x[1], x[2]);
  }
  ro.gate_sigma = o.gate;
  require_finite("--burn-in", o.burn_in, 0.0, false, "seconds from the first row");
  ro.burn_in = o.burn_in;
  if (!(o.lockout_fraction > 0.0 && o.lockout_fraction < 1.0))
    throw InputError("--lockout-fraction", "",
                     fmt::format("expected a fraction in (0, 1), got {}", o.lockout_fraction));
  ro.lockout_fraction = o.lockout_fraction;
  ro.lockout_window = o.lockout_window;
  if (o.recovery == "reinit") ro.lockout_recovery = LockoutRecovery::reinit;
  else if (o.recovery == "none") ro.lockout_recovery = LockoutRecovery::none;
  else throw InputError("--lockout-recovery", "", "expected reinit or none, got '" + o.recovery + "'");
  if (o.estimator == "ekf") ro.estimator = EstimatorKind::ekf;
  else if (o.estimator == "twin_ekf") ro.estimator = EstimatorKind::twin_ekf;
  else throw InputError("--estimator", "", "expected ekf or twin_ekf, got '" + o.estimator + "'");
  if (o.range_std == "use" || o.range_std == "ignore") ro.use_range_std = o.range_std == "use";
  else throw InputError("--range-std", "", "expected use or ignore, got '" + o.range_std + "'");
  if (o.bias_model != "constant" && o.bias_model != "affine")
    throw InputError("--bias-model", "", "expected constant or affine, got '" + o.bias_model + "'");
  if (o.calibrate_noise && o.calibrate.empty())
    throw InputError("--calibrate-noise", "",
                     "expected --calibrate-bias too (the noise is what the bias model leaves)");
  ro.calibrate_noise = o.calibrate_noise;
  if (!o.calibrate.empty()) {
    ro.calibrate_bias = o.bias_model == "affine" ? BiasCalibration::affine : BiasCalibration::constant;
    if (o.calibrate != "all") {
      const std::vector<double> w = parse_number_list(
          o.calibrate, "--calibrate-bias", "'all' or T0:T1 (the ground-truth window, s)", {2}, -1e12, 1e12, ':');
      ro.calib_t0 = w[0];
      ro.calib_t1 = w[1];
      if (!(ro.calib_t0 < ro.calib_t1))
        throw InputError("--calibrate-bias", "", "expected 'all' or T0:T1 with T0 < T1, got '" + o.calibrate + "'");
    }
  }
  ro.families.clear();
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = o.families.find(',', start);
    const std::string name = o.families.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const auto f = family_from_name(name);
    if (!f || *f == Family::none || *f == Family::centralized)
      throw InputError("--families", "", "expected names among cor1, prop1, prop2, thm5, thm6, got '" + name + "'");
    ro.families.push_back(*f);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  ro.activation_range = o.activation;
  return ro;
}

/// Every option the replay ran with (replay.json "options").
nlohmann::json options_json(const ReplayOptions& ro, const ReplayCliOptions& o, const std::string& prior_source,
                            const std::string& estimator_source, int num_ranges, const std::vector<int>& views) {
  EstimatorSpec spec = estimator_spec_of(ro.ekf, ro.P0);
  nlohmann::json fams = nlohmann::json::array();
  for (Family f : ro.families) fams.push_back(family_name(f));
  nlohmann::json j;
  j["estimator"] = estimator_kind_name(ro.estimator);
  j["ekf"] = uwb_log_ekf_entries(spec);
  j["ekf_source"] = estimator_source;
  if (ro.estimator == EstimatorKind::twin_ekf)
    j["twin"] = {{"prior_weight", ro.twin.prior_twin_weight}, {"weight_floor", ro.twin.weight_floor},
                 {"resolve_weight", ro.twin.resolve_weight},  {"constraint_weight", ro.twin.constraint_weight},
                 {"nis_window", ro.twin.nis_window},          {"motion_gate", ro.twin.motion_gate},
                 {"release_updates", ro.twin.release_updates}};
  j["prior"] = {
      {"source", prior_source},
      {"x", ro.init ? nlohmann::json({(*ro.init)(0), (*ro.init)(1), (*ro.init)(2)}) : nlohmann::json(nullptr)},
      {"P0_diagonal", {ro.P0(0, 0), ro.P0(1, 1), ro.P0(2, 2)}}};
  j["views"] = views;
  j["range_std"] = ro.use_range_std ? (ro.estimator == EstimatorKind::ekf ? "use" : "ignored (twin_ekf)") : "ignore";
  j["burn_in"] = ro.burn_in;
  j["gate"] = {{"sigma", ro.gate_sigma},
               {"lockout_fraction", ro.lockout_fraction},
               {"lockout_window_rows", ro.lockout_window},
               {"lockout_recovery", ro.lockout_recovery == LockoutRecovery::reinit ? "reinit" : "none"}};
  j["calibration"] = {
      {"bias_model", bias_calibration_name(ro.calibrate_bias)},
      {"noise", ro.calibrate_noise},
      {"window", o.calibrate.empty() ? nlohmann::json(nullptr)
                                     : nlohmann::json({number_or_null(ro.calib_t0), number_or_null(ro.calib_t1)})}};
  j["families"] = fams;
  j["activation_range"] = ro.activation_range;
  j["robots"] = replay_robots_json(ro, o.unicycle.has_value());
  j["num_ranges"] = num_ranges;
  return j;
}

void print_report(const ReplayReport& rep) {
  fmt::print("view {} (robot {}'s estimate of robot {}):\n", rep.view, rep.view, 3 - rep.view);
  if (rep.truth_rows > 0) {
    fmt::print(
        "  position RMSE {:.3f} m, heading RMSE {:.3f} rad, NEES {:.2f} (consistent: {:.2f}..{:.2f}) over {} rows{}\n",
        rep.position_rmse, rep.heading_rmse, rep.nees_mean, rep.nees_band_lo, rep.nees_band_hi, rep.truth_rows,
        rep.burn_in_rows > 0 ? fmt::format(" after a burn-in of {} rows", rep.burn_in_rows) : "");
    fmt::print(
        "  error bound |e|: max {:.3f} m, p99 {:.3f}, p95 {:.3f}, p50 {:.3f}  (the gamma of Prop 1 / 2); "
        "E|e| {:.3f} m, E|e|^2 {:.4f} m^2\n",
        rep.error_max, rep.error_p99, rep.error_p95, rep.error_p50, rep.error_mean, rep.error_mean_square);
    fmt::print("  closest approach at t = {:.1f} s: true {:.3f} m, estimated {:.3f} m (smallest estimate {:.3f} m)\n",
               rep.closest_t, rep.closest_true, rep.closest_estimated, rep.min_estimated);
    if (rep.layout_has_twin) fmt::print("  wrong-basin rows (nearer the mirror twin): {}\n", rep.wrong_basin_steps);
  } else {
    fmt::print("  no ground truth: accuracy not assessed\n");
  }
  if (rep.calibrated) {
    fmt::print("  calibration on {} rows with ground truth{}\n", rep.calibration_rows,
               std::isfinite(rep.common_mode_variance)
                   ? fmt::format(", common-mode variance {:.5f} m^2", rep.common_mode_variance)
                   : "");
    for (const auto& [name, a] : {std::pair{"in sample", rep.in_sample}, std::pair{"out of sample", rep.out_of_sample}})
      if (a.rows > 0)
        fmt::print("    {:<13} {:>6} rows: position RMSE {:.3f} m, NEES {:.2f} ({:.2f}..{:.2f})\n", name, a.rows,
                   a.position_rmse, a.nees_mean, a.nees_band_lo, a.nees_band_hi);
  }
  fmt::print("  {:<10} {:>8} {:>6} {:>8} {:>9} {:>9} {:>9} {:>10}", "pair", "measured", "used", "rejected", "bias",
             "slope", "innov rms", "truth std");
  if (rep.calibrated) fmt::print("  {:>21}  {:>21}", "in: rms before/after", "out: rms before/after");
  fmt::print("\n");
  for (const auto& p : rep.pairs) {
    fmt::print("  {:<10} {:>8} {:>6} {:>8} {:>9.4f} {:>9.4f} {:>9.4f} {:>10}", p.name, p.measured, p.used, p.rejected,
               p.bias, p.bias_slope, p.innovation_rms,
               p.truth_residual_std ? fmt::format("{:.4f}", *p.truth_residual_std) : "-");
    if (rep.calibrated)
      fmt::print("  {:>10.4f} {:>10.4f}  {:>10.4f} {:>10.4f}", p.in_sample.rms_before, p.in_sample.rms_after,
                 p.out_of_sample.rms_before, p.out_of_sample.rms_after);
    fmt::print("\n");
  }
  fmt::print("  {:<8} {:>7} {:>11} {:>15}", "family", "active", "infeasible", "true violation");
  const bool unicycle = rep.unicycle_offset > 0.0;
  if (unicycle) fmt::print(" {:>12} {:>9} {:>9}", "turn-limited", "reversals", "max |w|");
  fmt::print("\n");
  for (const auto& f : rep.families) {
    fmt::print("  {:<8} {:>7} {:>11} {:>15}", family_name(f.family), f.active_steps, f.infeasible_steps,
               f.true_violation_steps);
    if (unicycle) fmt::print(" {:>12} {:>9} {:>9.3f}", f.turn_limited_steps, f.reversal_steps, f.max_abs_omega);
    fmt::print("\n");
  }
  if (unicycle)
    fmt::print(
        "  unicycles with offset {:g} m (turn-rate limit {:g} rad/s): logged lateral velocity RMS {:.4f} m/s, "
        "forward {:.4f} m/s{}\n",
        rep.unicycle_offset, rep.turn_rate_limit, rep.lateral_speed_rms, rep.forward_speed_rms,
        rep.lateral_velocity_suspect ? " (not a unicycle's: check the log's velocity frame)" : "");
}

int run_replay(const ReplayCliOptions& o) {
  ReplayOptions ro = replay_options(o);
  std::vector<int> views;
  if (o.view == "1" || o.view == "2") views = {o.view == "1" ? 1 : 2};
  else if (o.view == "both") views = {1, 2};
  else throw InputError("--view", "", "expected 1, 2 or both, got '" + o.view + "'");
  const std::string params_path = replay_parameter_file(o.log, o.params, "--params");
  const ParameterSet ps = load_parameter_set(params_path);
  UwbLogReader log(o.log, ps);
  const std::string estimator_source =
      set_replay_estimator(ro, log.header(), log.num_ranges(), ReplayEstimatorChoice{o.Q, o.V, o.P0, o.beta, o.ekf});
  ro.unicycle_offset = replay_unicycle_offset(o.unicycle, log.header(), "--unicycle");  // l < R: checked by replay_log
  const std::string prior_source = ro.init             ? "--init"
                                   : log.header().init ? "the log's '# init:' line"
                                                       : "the first row's ground truth";

  StagedOutputDir out(o.out, "--out", "replay");
  std::vector<ReplayReport> reports;
  std::vector<std::string> figs;
  nlohmann::json figure_rows;
  for (std::size_t v = 0; v < views.size(); ++v) {
    ro.view = views[v];
    if (v > 0) log.rewind();
    ReplayFiles files(out.path(), ro, v == 0 ? "replay.csv" : "replay_view2.csv");
    reports.push_back(replay_log(log, ps, ro, &files));
    const std::string plotted = files.finish(out.path());
    if (v == 0) {
      if (o.plots) figs = figures(out.path(), reports.back(), o, plotted);
      figure_rows = {{"file", plotted}, {"stride", files.stride()}, {"rows", files.plotted()}};
    }
  }
  ro.view = views.front();

  nlohmann::json j;
  j["tool"] = "relsafe";
  j["version"] = kVersion;
  j["command"] = "replay";
  j["log"] = o.log;
  j["parameter_set"] = {{"name", ps.name}, {"file", params_path}};
  j["options"] = options_json(ro, o, prior_source, estimator_source, log.num_ranges(), views);
  j["estimator"] = replay_estimator_json(ro);
  j.update(replay_report_json(reports.front(), ro));
  nlohmann::json per_view = nlohmann::json::array();
  for (const auto& r : reports) per_view.push_back(replay_report_json(r, ro));
  j["views"] = per_view;
  j["input_for_families"] = log.has_vref() ? "vref (nominal) filtered by each family" : "logged velocity";
  j["figures"] = figs;
  j["figure_rows"] = figure_rows;
  write_file_atomic(out.path() / "replay.json", j.dump(2) + "\n");
  out.commit();

  for (const auto& r : reports)
    if (r.lateral_velocity_suspect)
      fmt::print(stderr,
                 "relsafe: warning: view {}: --unicycle: the logged lateral velocity (RMS {:.4f} m/s) is more than "
                 "{:g} of the forward velocity's (RMS {:.4f} m/s): not a unicycle's, or not in the body frame\n",
                 r.view, r.lateral_speed_rms, ReplayReport::kMaxLateralShare, r.forward_speed_rms);
  for (const auto& r : reports) {
    int negative = 0;
    for (const auto& p : r.pairs) negative += p.negative;
    if (negative > 0)
      fmt::print(stderr,
                 "relsafe: warning: view {}: {} measured range(s) below 0 m, used as measured (replay.json: "
                 "pairs[].negative)\n",
                 r.view, negative);
  }
  for (const auto& r : reports)
    for (const auto& e : r.lockouts)
      fmt::print(stderr,
                 "relsafe: warning: view {}: gate lock-out at t = {:.2f} s: {:.0f} % of the ranges rejected over the "
                 "last {} rows; {}\n",
                 r.view, e.t, 100.0 * e.rejected_fraction, ro.lockout_window,
                 ro.lockout_recovery == LockoutRecovery::none ? "not recovered (--lockout-recovery none)"
                 : e.reinitialised                            ? "re-initialised from the ranges"
                                   : "covariance inflated (the estimate fits the ranges; the gate is too tight)");
  if (!o.quiet) {
    fmt::print("replay of {} ({} rows, {:.1f} s) with parameter set {}; estimator {} ({})\n", o.log,
               reports.front().rows, reports.front().duration, ps.name, estimator_kind_name(ro.estimator),
               estimator_source);
    for (const auto& r : reports) print_report(r);
    fmt::print("wrote {}\n", out.target().string());
  }
  return 0;
}

}  // namespace

Command add_replay_command(CLI::App& app) {
  auto o = std::make_shared<ReplayCliOptions>();
  auto Q = std::make_shared<double>(), V = std::make_shared<double>(), P0 = std::make_shared<double>(),
       beta = std::make_shared<double>();
  auto no_plots = std::make_shared<bool>(false);
  CLI::App* sub =
      app.add_subcommand("replay", "run a recorded UWB log through the relative EKF and the safety filters");
  sub->add_option("log", o->log, "log file (CSV, docs/replay.md), e.g. from relsafe simulate --log")->required();
  sub->add_option("--params", o->params, "parameter set (default: the log's '# params:' line)");
  sub->add_option("--out", o->out, output_dir_help("output directory"))->capture_default_str();
  sub->add_option("--init", o->init, "prior estimate x,y,psi of robot 2 in robot 1's frame");
  sub->add_option("--gate", o->gate, "reject ranges whose innovation exceeds this many sigmas (0: off)")
      ->capture_default_str();
  sub->add_option("--calibrate-bias", o->calibrate,
                  "fit a bias per tag pair to ground truth (--bias-model) on a window: 'all' or T0:T1 (s)");
  sub->add_option("--bias-model", o->bias_model, "constant or affine (c + s d) per pair")->capture_default_str();
  sub->add_flag("--calibrate-noise", o->calibrate_noise,
                "also fit the common-mode variance and the per-pair variances on the calibration window");
  sub->add_option("--estimator", o->estimator, "ekf or twin_ekf (the bank over the pose and its mirror twin)")
      ->capture_default_str();
  sub->add_option("--ekf", o->ekf,
                  "estimator options as in a log's '# ekf:' line, e.g. 'prediction=exact_se2 update=sequential "
                  "common_mode=0.002' (docs/replay.md); default: the log's, else the recommended continuous-time form");
  sub->add_option("--view", o->view, "1 (robot 1's estimate), 2 (robot 2's, from the same log) or both")
      ->capture_default_str();
  sub->add_option("--burn-in", o->burn_in, "s from the first row left out of the statistics")->capture_default_str();
  sub->add_option("--lockout-fraction", o->lockout_fraction,
                  "gate lock-out: more than this fraction of the ranges rejected over --lockout-window rows")
      ->capture_default_str();
  sub->add_option("--lockout-window", o->lockout_window, "rows of the lock-out detector")
      ->check(integer_in(1, 1000000))
      ->capture_default_str();
  sub->add_option("--lockout-recovery", o->recovery, "reinit (from the ranges) or none (warn only)")
      ->capture_default_str();
  sub->add_option("--range-std", o->range_std, "use or ignore the log's std_n_m columns")->capture_default_str();
  sub->add_option("--Q", *Q, "per_step velocity-noise variance (times I6); default: the log's");
  sub->add_option("--V", *V, "range variance of the EKF; default: the log's, else 0.01");
  sub->add_option("--P0", *P0, "prior covariance (times I3); default: the log's, else 0.1");
  sub->add_option("--beta", *beta, "DEKF beta (4.30); default: the log's, else 0");
  sub->add_option("--families", o->families, "families for the open-loop analysis")->capture_default_str();
  sub->add_option("--activation-range", o->activation, "m; filter activation below this measured range")
      ->capture_default_str();
  sub->add_option(
      "--unicycle", o->unicycle,
      "m: the robots are unicycles (differential drive) steering the point this far ahead of the wheel axis");
  sub->add_flag("--no-plots", *no_plots, "do not render figures");
  sub->add_flag("-q,--quiet", o->quiet, "no report on the terminal");
  return {sub, [=] {
            if (sub->count("--Q")) o->Q = *Q;
            if (sub->count("--V")) o->V = *V;
            if (sub->count("--P0")) o->P0 = *P0;
            if (sub->count("--beta")) o->beta = *beta;
            o->plots = !*no_plots;
            return run_replay(*o);
          }};
}

}  // namespace relsafe::cli
