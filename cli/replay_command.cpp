// `relsafe replay`: run a recorded UWB log through robot 1's EKF and every filter family, and report
// how good the estimate is (RMSE, NEES, the empirical error bound γ) — docs/replay.md.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "output_dir.hpp"
#include "plot.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/replay.hpp"
#include "relsafe/version.hpp"

namespace fs = std::filesystem;

namespace relsafe::cli {
namespace {

struct ReplayCliOptions {
  std::string log, params, out = "out/replay", init, calibrate, families = "cor1,prop1,prop2,thm5,thm6";
  double gate = 0.0;
  std::optional<double> Q, V, P0, beta;
  double activation = 2.0;
  bool plots = true, quiet = false;
};

RelState parse_init(const std::string& s) {
  RelState x;
  std::istringstream in(s);
  char c1 = 0, c2 = 0;
  if (!(in >> x(0) >> c1 >> x(1) >> c2 >> x(2)) || c1 != ',' || c2 != ',' || !x.allFinite())
    throw InputError("--init", "", "expected x,y,psi (three numbers), got '" + s + "'");
  return x;
}

std::string csv_of(const ReplayResult& r, const UwbLog& log, const ReplayOptions& o) {
  std::string out = "t,p12x_hat,p12y_hat,psi12_hat,sigma_x,sigma_y,sigma_psi,p12x,p12y,psi12,err,heading_err,nees";
  for (const auto& p : r.report.pairs) out += ",innov_" + p.name.substr(6) + ",rejected_" + p.name.substr(6);
  for (Family f : o.families) {
    const std::string n(family_name(f));
    out += fmt::format(",{0}_vx,{0}_vy,{0}_constraint,{0}_active,{0}_infeasible,{0}_true_violation", n);
  }
  out += "\n";
  (void)log;
  for (const ReplayStep& s : r.steps) {
    fmt::memory_buffer b;
    auto put = [&](double x) {
      if (std::isfinite(x)) fmt::format_to(std::back_inserter(b), "{:.9g},", x);
      else fmt::format_to(std::back_inserter(b), ",");
    };
    put(s.t);
    for (int i = 0; i < 3; ++i) put(s.x_hat(i));
    for (int i = 0; i < 3; ++i) put(std::sqrt(std::max(s.P(i, i), 0.0)));
    for (int i = 0; i < 3; ++i) put(s.truth ? (*s.truth)(i) : NAN);
    put(s.pos_error);
    put(s.heading_error);
    put(s.nees);
    for (Eigen::Index k = 0; k < s.innovation.size(); ++k) {
      put(s.innovation(k));
      fmt::format_to(std::back_inserter(b), "{},", int(s.rejected(k)));
    }
    for (const auto& f : s.family) {
      put(f.v.x());
      put(f.v.y());
      put(f.constraint_value);
      fmt::format_to(std::back_inserter(b), "{},{},{},", int(f.active), int(f.infeasible), int(f.true_violation));
    }
    std::string line(b.data(), b.size());
    line.back() = '\n';
    out += line;
  }
  return out;
}

nlohmann::json number_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

std::vector<std::string> figures(const fs::path& dir, const ReplayResult& r, const ReplayCliOptions& o) {
  std::vector<std::string> made;
  const bool truth = r.report.has_truth;
  {
    std::ostringstream g;
    g << "set size ratio -1\nset xlabel 'x in robot 1 frame [m]'\nset ylabel 'y in robot 1 frame [m]'\n";
    g << fmt::format("set title {} noenhanced\n", gp_quote("relative position of robot 2 in robot 1's frame: " + o.log));
    g << "plot 'replay.csv' skip 1 using 2:3 with lines lw 2 lc rgb '#d62728' title 'estimate'";
    if (truth) g << ", '' skip 1 using 8:9 with lines lw 2 lc rgb 'black' title 'ground truth'";
    g << "\n";
    if (render_gnuplot(dir, "relative_trajectory", g.str(), 800, 700)) made.push_back("relative_trajectory.png");
  }
  if (truth) {
    std::ostringstream g;
    g << "set multiplot layout 2,1\nset xlabel 't [s]'\nset key top right\n";
    g << "set ylabel '|e| [m]'\nset title 'position error and 3 (sigma_x^2 + sigma_y^2)^{1/2}'\n";
    g << "plot 'replay.csv' skip 1 using 1:11 with lines lw 2 lc rgb '#1f77b4' title '|e|', "
         "'' skip 1 using 1:(3*sqrt($5**2+$6**2)) with lines dt 2 lc rgb 'black' title '3{/Symbol s}'\n";
    g << "set ylabel 'heading error [rad]'\nset title 'heading error with {/Symbol \\261}3{/Symbol s}_{/Symbol y}'\n";
    g << "plot 'replay.csv' skip 1 using 1:12 with lines lw 2 lc rgb '#1f77b4' title 'e_{/Symbol y}', "
         "'' skip 1 using 1:(3*$7) with lines dt 2 lc rgb 'black' title '+3{/Symbol s}', "
         "'' skip 1 using 1:(-3*$7) with lines dt 2 lc rgb 'black' notitle\n";
    g << "unset multiplot\n";
    if (render_gnuplot(dir, "errors", g.str(), 1000, 800)) made.push_back("errors.png");
  }
  {
    // One panel per tag pair: innovations used (line) and gated out (crosses).
    std::ostringstream g;
    const int n = static_cast<int>(r.report.pairs.size());
    const int cols = n > 1 ? 2 : 1, rows = (n + cols - 1) / cols;
    g << "set xlabel 't [s]'\nset ylabel 'innovation [m]'\nset key top right\n";
    g << fmt::format("set multiplot layout {},{} title 'range innovations per tag pair'\n", rows, cols);
    for (int k = 0; k < n; ++k) {
      const int col = 14 + 2 * k;
      const std::string& name = r.report.pairs[static_cast<std::size_t>(k)].name;
      g << fmt::format("set title {} noenhanced\n", gp_quote("tag pair " + name.substr(6, 1) + "-" + name.substr(8)));
      g << fmt::format("plot 'replay.csv' skip 1 using 1:(${1}==0 ? ${0} : 1/0) with points pt 7 ps 0.3 "
                       "lc rgb '#1f77b4' title 'used', '' skip 1 using 1:(${1}==1 ? ${0} : 1/0) with points pt 2 "
                       "ps 0.6 lc rgb '#d62728' title 'rejected'\n",
                       col, col + 1);
    }
    g << "unset multiplot\n";
    if (render_gnuplot(dir, "residuals", g.str(), 1100, 300 * rows + 100)) made.push_back("residuals.png");
  }
  return made;
}

int run_replay(const ReplayCliOptions& o) {
  std::string params_path = o.params;
  if (params_path.empty()) {
    const std::string ref = uwb_log_params_file(o.log);
    if (ref.empty())
      throw InputError(o.log, "params", "expected --params PARAMS.yaml (the log has no '# params:' line)");
    const fs::path p = fs::path(ref).is_absolute() ? fs::path(ref) : fs::path(o.log).parent_path() / ref;
    params_path = p.lexically_normal().string();
  }
  const ParameterSet ps = load_parameter_set(params_path);
  const UwbLog log = read_uwb_log(o.log, ps);

  ReplayOptions ro;
  ro.ekf.Q = o.Q.value_or(log.header.Q.value_or(0.0025)) * Mat6::Identity();
  ro.ekf.range_variance = o.V.value_or(log.header.V.value_or(0.01));
  ro.ekf.beta = o.beta.value_or(log.header.beta.value_or(0.0));
  ro.P0 = o.P0.value_or(log.header.P0.value_or(0.1)) * Mat3::Identity();
  if (!(ro.ekf.range_variance > 0.0)) throw InputError("--V", "", "expected a range variance > 0");
  if (!o.init.empty()) ro.init = parse_init(o.init);
  if (o.gate < 0.0) throw InputError("--gate", "", "expected a number of standard deviations >= 0");
  ro.gate_sigma = o.gate;
  if (!o.calibrate.empty()) {
    ro.calibrate_bias = true;
    if (o.calibrate != "all") {
      std::istringstream in(o.calibrate);
      char colon = 0;
      if (!(in >> ro.calib_t0 >> colon >> ro.calib_t1) || colon != ':' || !(ro.calib_t0 < ro.calib_t1))
        throw InputError("--calibrate-bias", "", "expected 'all' or T0:T1 with T0 < T1, got '" + o.calibrate + "'");
    }
  }
  ro.families.clear();
  std::istringstream fl(o.families);
  for (std::string name; std::getline(fl, name, ',');) {
    const auto f = family_from_name(name);
    if (!f || *f == Family::none || *f == Family::centralized)
      throw InputError("--families", "", "expected names among cor1, prop1, prop2, thm5, thm6, got '" + name + "'");
    ro.families.push_back(*f);
  }
  ro.activation_range = o.activation;

  StagedOutputDir out(o.out, "--out", "replay");
  const ReplayResult r = replay_log(log, ps, ro);
  write_file_atomic(out.path() / "replay.csv", csv_of(r, log, ro));
  std::vector<std::string> figs;
  if (o.plots) figs = figures(out.path(), r, o);

  const ReplayReport& rep = r.report;
  nlohmann::json j;
  j["tool"] = "relsafe";
  j["version"] = kVersion;
  j["command"] = "replay";
  j["log"] = o.log;
  j["parameter_set"] = {{"name", ps.name}, {"file", params_path}};
  j["estimator"] = {{"Q", ro.ekf.Q(0, 0)}, {"V", ro.ekf.range_variance}, {"P0", ro.P0(0, 0)}, {"beta", ro.ekf.beta},
                    {"gate_sigma", ro.gate_sigma}, {"bias", ro.calibrate_bias ? "calibrated" : "none"}};
  j["rows"] = rep.rows;
  j["duration"] = rep.duration;
  j["ground_truth_rows"] = rep.truth_rows;
  j["position_rmse"] = number_or_null(rep.position_rmse);
  j["heading_rmse"] = number_or_null(rep.heading_rmse);
  j["nees"] = {{"mean", number_or_null(rep.nees_mean)},
               {"band95", {number_or_null(rep.nees_band_lo), number_or_null(rep.nees_band_hi)}},
               {"dof", 3}};
  j["error_bound"] = {{"max", number_or_null(rep.error_max)}, {"p50", number_or_null(rep.error_p50)},
                      {"p95", number_or_null(rep.error_p95)}, {"p99", number_or_null(rep.error_p99)}};
  j["rejected_measurements"] = rep.rejected;
  nlohmann::json pairs = nlohmann::json::array();
  for (const auto& p : rep.pairs)
    pairs.push_back({{"pair", p.name}, {"measured", p.measured}, {"used", p.used}, {"rejected", p.rejected},
                     {"bias", p.bias}, {"bias_samples", p.bias_samples}, {"innovation_mean", p.innovation_mean},
                     {"innovation_rms", p.innovation_rms},
                     {"truth_residual_mean", p.truth_residual_mean ? nlohmann::json(*p.truth_residual_mean) : nullptr},
                     {"truth_residual_std", p.truth_residual_std ? nlohmann::json(*p.truth_residual_std) : nullptr}});
  j["pairs"] = pairs;
  nlohmann::json fams = nlohmann::json::array();
  for (const auto& f : rep.families)
    fams.push_back({{"family", family_name(f.family)}, {"active_steps", f.active_steps},
                    {"infeasible_steps", f.infeasible_steps}, {"true_violation_steps", f.true_violation_steps},
                    {"max_constraint_value", number_or_null(f.max_constraint_value)}});
  j["families"] = fams;
  j["input_for_families"] = log.has_vref ? "vref1 (nominal) filtered by each family" : "logged v1";
  j["figures"] = figs;
  write_file_atomic(out.path() / "replay.json", j.dump(2) + "\n");
  out.commit();

  if (!o.quiet) {
    fmt::print("replay of {} ({} rows, {:.1f} s) with parameter set {}\n", o.log, rep.rows, rep.duration, ps.name);
    if (rep.truth_rows > 0) {
      fmt::print("  position RMSE {:.3f} m, heading RMSE {:.3f} rad, NEES {:.2f} (consistent: {:.2f}..{:.2f})\n",
                 rep.position_rmse, rep.heading_rmse, rep.nees_mean, rep.nees_band_lo, rep.nees_band_hi);
      fmt::print("  error bound |e|: max {:.3f} m, p99 {:.3f}, p95 {:.3f}, p50 {:.3f}  (the gamma of Prop 1 / 2)\n",
                 rep.error_max, rep.error_p99, rep.error_p95, rep.error_p50);
    } else {
      fmt::print("  no ground truth: accuracy not assessed\n");
    }
    fmt::print("  {:<10} {:>8} {:>6} {:>8} {:>9} {:>9} {:>10}\n", "pair", "measured", "used", "rejected", "bias",
               "innov rms", "truth std");
    for (const auto& p : rep.pairs)
      fmt::print("  {:<10} {:>8} {:>6} {:>8} {:>9.4f} {:>9.4f} {:>10}\n", p.name, p.measured, p.used, p.rejected, p.bias,
                 p.innovation_rms, p.truth_residual_std ? fmt::format("{:.4f}", *p.truth_residual_std) : "-");
    fmt::print("  {:<8} {:>7} {:>11} {:>15}\n", "family", "active", "infeasible", "true violation");
    for (const auto& f : rep.families)
      fmt::print("  {:<8} {:>7} {:>11} {:>15}\n", family_name(f.family), f.active_steps, f.infeasible_steps,
                 f.true_violation_steps);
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
  CLI::App* sub = app.add_subcommand("replay", "run a recorded UWB log through the relative EKF and the safety filters");
  sub->add_option("log", o->log, "log file (CSV, docs/replay.md), e.g. from relsafe simulate --log")->required();
  sub->add_option("--params", o->params, "parameter set (default: the log's '# params:' line)");
  sub->add_option("--out", o->out, output_dir_help("output directory"))->capture_default_str();
  sub->add_option("--init", o->init, "prior estimate x,y,psi of robot 2 in robot 1's frame");
  sub->add_option("--gate", o->gate, "reject ranges whose innovation exceeds this many sigmas (0: off)")
      ->capture_default_str();
  sub->add_option("--calibrate-bias", o->calibrate,
                  "estimate a constant bias per tag pair from ground truth: 'all' or a window T0:T1 (s)");
  sub->add_option("--Q", *Q, "velocity-noise variance (times I6); default: the log's, else 0.0025");
  sub->add_option("--V", *V, "range variance of the EKF; default: the log's, else 0.01");
  sub->add_option("--P0", *P0, "prior covariance (times I3); default: the log's, else 0.1");
  sub->add_option("--beta", *beta, "DEKF beta (4.30); default: the log's, else 0");
  sub->add_option("--families", o->families, "families for the open-loop analysis")->capture_default_str();
  sub->add_option("--activation-range", o->activation, "m; filter activation below this measured range")
      ->capture_default_str();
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
