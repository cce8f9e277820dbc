// `relsafe consistency`: is the estimator's covariance a statement about its error, and does Theorem 6
// deliver the risk it promises? For each variant of a scenario: the NEES over a Monte Carlo campaign
// with its χ² band, the wrong-basin steps, the achieved versus nominal violation rates, and (with
// --calibrate) the covariance inflation κ chosen on a separate calibration campaign and the rates it
// achieves on the evaluation seed. See docs/trust.md.
#include <fmt/format.h>

#include <chrono>
#include <memory>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "option_parsing.hpp"
#include "output_dir.hpp"
#include "plot.hpp"
#include "progress.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/simulator.hpp"
#include "relsafe/version.hpp"
#include "simulation_report.hpp"

namespace fs = std::filesystem;

namespace relsafe::cli {
namespace {

struct ConsistencyOptions {
  std::string scenario;
  std::string variant;
  std::optional<int> runs;
  std::optional<std::uint64_t> seed;
  std::string out = "out/consistency";
  int threads = 0;
  std::vector<std::string> overrides;
  bool calibrate = false;
  std::optional<int> calibration_runs;
  std::optional<std::uint64_t> calibration_seed;
  bool plots = true;
  bool quiet = false;
};

struct VariantConsistency {
  std::string name;
  Scenario scenario;
  CalibratedCampaign campaign;
};

double rate(int k, int n) { return n > 0 ? static_cast<double>(k) / n : 0.0; }

nlohmann::json outcome_json(const CampaignSummary& t) {
  return {{"runs", t.runs},
          {"runs_with_collision", t.runs_with_collision},
          {"min_distance", t.min_distance},
          {"infeasible_steps", t.infeasible_steps},
          {"wrong_basin_steps", t.wrong_basin_steps},
          {"wrong_basin_near_steps", t.wrong_basin_near_steps},
          {"runs_with_wrong_basin", t.runs_with_wrong_basin},
          {"nees", nees_json(t.nees)},
          {"violation", violation_json(t)}};
}

/// One progress bar per stage of the calibrated campaign.
class StageBars {
 public:
  StageBars(std::string name, bool enabled) : name_(std::move(name)), enabled_(enabled) {}
  ~StageBars() { finish(); }
  void update(CampaignStage stage, int done, int total) {
    if (!bar_ || stage != stage_) {
      finish();
      stage_ = stage;
      static constexpr const char* kSuffix[] = {"", " (cal)", " (after)"};
      bar_ = std::make_unique<ProgressBar>(name_ + kSuffix[static_cast<int>(stage)], enabled_);
    }
    bar_->update(done, total);
  }
  void finish() {
    if (bar_) bar_->finish();
    bar_.reset();
  }

 private:
  std::string name_;
  bool enabled_;
  CampaignStage stage_ = CampaignStage::evaluation;
  std::unique_ptr<ProgressBar> bar_;  // not std::optional: GCC 12 -O2 warns maybe-uninitialized on it
};

std::string nees_csv(const VariantConsistency& v) {
  std::string out = "t,anees,band_lo,band_hi";
  if (v.campaign.calibrated) out += ",anees_calibrated";
  out += "\n";
  const double Ts = v.scenario.estimator.Ts;
  for (std::size_t k = 0; k < v.campaign.before.anees.size(); ++k) {
    out += fmt::format("{:.9g},{:.9g},{:.9g},{:.9g}", static_cast<double>(k) * Ts, v.campaign.before.anees[k],
                       v.campaign.before.totals.nees.band_lo, v.campaign.before.totals.nees.band_hi);
    if (v.campaign.calibrated)
      out += fmt::format(",{:.9g}", k < v.campaign.after.anees.size() ? v.campaign.after.anees[k] : 0.0);
    out += "\n";
  }
  return out;
}

std::vector<std::string> write_consistency_figures(const fs::path& dir, const std::vector<VariantConsistency>& vs) {
  std::vector<std::string> made;
  if (vs.empty()) return made;
  const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  {
    std::ostringstream g;
    const NeesConsistency& n0 = vs.front().campaign.before.totals.nees;
    g << "set logscale y\nset xlabel 't [s]'\nset ylabel 'ANEES (mean NEES over runs and robots)'\n";
    g << "set key top right\nset format y '10^{%L}'\n";
    g << fmt::format("set title {} noenhanced\n",
                     gp_quote(fmt::format("{}: NEES over {} runs x 2 robots; 95% χ² band [{:.2f}, {:.2f}] shaded",
                                          vs.front().scenario.name, vs.front().campaign.before.totals.runs, n0.band_lo,
                                          n0.band_hi)));
    g << fmt::format(
        "set object 1 rect from graph 0, first {:g} to graph 1, first {:g} fc rgb '#999999' "
        "fs transparent solid 0.35 noborder behind\n",
        n0.band_lo, n0.band_hi);
    g << "plot 3 with lines dt 2 lc rgb 'black' title 'expected (3)'";
    for (std::size_t i = 0; i < vs.size(); ++i)
      g << fmt::format(", {} skip 1 using 1:2 with lines lw 2 lc rgb '{}' title {} noenhanced",
                       gp_quote(vs[i].name + "/nees.csv"), colors[i % 6], gp_quote(vs[i].name));
    g << "\n";
    if (render_gnuplot(dir, "nees", g.str(), 1000, 600)) made.push_back("nees.png");
  }
  {
    // Achieved vs nominal violation rates (before / after calibration).
    std::string csv = "variant,nominal,c1,true,c1_calibrated,true_calibrated\n";
    for (const auto& v : vs) {
      const CampaignSummary& b = v.campaign.before.totals;
      const CampaignSummary& a = v.campaign.calibrated ? v.campaign.after.totals : v.campaign.before.totals;
      csv += fmt::format("{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", v.name, b.nominal_violation_rate,
                         rate(b.c1_violation_steps, b.checked_steps), rate(b.true_violation_steps, b.checked_steps),
                         rate(a.c1_violation_steps, a.checked_steps), rate(a.true_violation_steps, a.checked_steps));
    }
    write_file_atomic(dir / "violation_rates.csv", csv);
    std::ostringstream g;
    g << "set style data histograms\nset style histogram clustered gap 1\nset style fill solid 0.8 border -1\n";
    g << "set ylabel 'rate per checked robot-step'\nset yrange [0:1]\nset key top left\nset xtics rotate by -15 noenhanced\n";
    g << fmt::format("set title {} noenhanced\n",
                     gp_quote(vs.front().scenario.name +
                              ": violation rates (C1bar: the Markov event of Thm 6; true: p^Tv > w alpha h(p))"));
    g << "plot 'violation_rates.csv' skip 1 using 2:xtic(1) title 'nominal eta/2' lc rgb '#444444', "
         "'' skip 1 using 3 title 'C1bar' lc rgb '#d62728', '' skip 1 using 4 title 'true' lc rgb '#ff7f0e'";
    bool any_cal = false;
    for (const auto& v : vs) any_cal |= v.campaign.calibrated;
    if (any_cal)
      g << ", '' skip 1 using 5 title 'C1bar, calibrated' lc rgb '#1f77b4', "
           "'' skip 1 using 6 title 'true, calibrated' lc rgb '#2ca02c'";
    g << "\n";
    if (render_gnuplot(dir, "violation_rates", g.str(), 1000, 600)) made.push_back("violation_rates.png");
  }
  return made;
}

int run_consistency(const ConsistencyOptions& opt) {
  if (opt.runs && (*opt.runs < 2 || *opt.runs > 1000000))
    throw InputError("--runs", "", fmt::format("expected an integer from 2 to 1000000, got {}", *opt.runs));
  if (opt.calibration_runs && (*opt.calibration_runs < 1 || *opt.calibration_runs > 1000000))
    throw InputError("--calibration-runs", "",
                     fmt::format("expected an integer from 1 to 1000000, got {}", *opt.calibration_runs));
  ScenarioLoadOptions load;
  load.overrides = opt.overrides;
  load.only_variant = opt.variant;
  std::vector<Scenario> scenarios = load_scenario(opt.scenario, load);
  if (robot_count(scenarios.front()) != 2)  // the per-step ANEES is that of the pair's two estimators
    throw InputError(
        opt.scenario, "robots",
        fmt::format("expected a two-robot scenario for consistency (got {} robots)", robot_count(scenarios.front())));
  for (Scenario& sc : scenarios) {
    if (opt.runs) sc.runs = *opt.runs;
    if (opt.seed) sc.seed = *opt.seed;
    if (sc.runs < 2) sc.runs = 2;  // a band needs several runs
  }
  const std::uint64_t eval_seed = scenarios.front().seed;
  const std::uint64_t cal_seed = opt.calibration_seed ? *opt.calibration_seed : eval_seed + 1;
  if (opt.calibrate && cal_seed == eval_seed)
    throw InputError("--calibration-seed", "", "expected a seed different from the evaluation seed");

  StagedOutputDir out(opt.out, "--out", "consistency");
  const bool progress = !opt.quiet && stderr_is_terminal();
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<VariantConsistency> results;
  for (const Scenario& sc : scenarios) {
    VariantConsistency v;
    v.name = variant_name(sc);
    v.scenario = sc;
    CampaignOptions eval;
    eval.runs = sc.runs;
    eval.seed = sc.seed;
    eval.threads = opt.threads;
    std::optional<CalibrationCampaign> cal;
    if (opt.calibrate) cal = CalibrationCampaign{opt.calibration_runs ? *opt.calibration_runs : sc.runs, cal_seed};
    StageBars bars(v.name, progress);
    v.campaign = run_calibrated_campaign(
        sc, eval, cal, [&bars](CampaignStage st, int done, int total) { bars.update(st, done, total); });
    bars.finish();
    fs::create_directories(out.path() / v.name);
    write_file_atomic(out.path() / v.name / "nees.csv", nees_csv(v));
    results.push_back(std::move(v));
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<std::string> figures;
  if (opt.plots) figures = write_consistency_figures(out.path(), results);

  nlohmann::json j;
  j["tool"] = "relsafe";
  j["version"] = kVersion;
  j["command"] = "consistency";
  j["scenario"] = {{"file", opt.scenario}, {"name", scenarios.front().name}};
  j["overrides"] = opt.overrides;
  j["seed"] = eval_seed;
  j["runs"] = scenarios.front().runs;
  j["definitions"] = {
      {"nees",
       "e^T P^-1 e of the full state [p; psi] (heading wrapped), per step averaged over runs and both robots; "
       "band: [chi2_{3M}(0.025)/M, chi2_{3M}(0.975)/M], M = 2 runs"},
      {"checked_steps", "robot-steps where the filter was active and its QP feasible (the premise of Thm 6)"},
      {"c1_violation",
       "the event C1bar of Thm 6's proof at the applied v: min over enforced hypotheses of "
       "p_hat^T v - w alpha h(p_hat) + |e| k_b + w alpha (|e|^2 + 4R|e|) > 0, with the actual e"},
      {"true_violation", "p^T v > w alpha (|p|^2 - 4R^2) at the true p (implied by C1, so its rate is <= C1bar's)"},
      {"nominal_rate", "eta/2: Thm 6's Markov bound on P(C1bar) per robot"},
      {"calibration",
       "kappa >= 1 solves sum[k_b sqrt(kappa trP) + w alpha (kappa trP + 4R sqrt(kappa trP))] = "
       "sum Gamma_1 over the active robot-steps of the calibration campaign; the evaluation campaign "
       "uses filter.moment_inflation = kappa"}};
  nlohmann::json vars = nlohmann::json::array();
  for (const auto& v : results) {
    nlohmann::json jv = {{"name", v.name},
                         {"estimator", estimator_kind_name(v.scenario.estimator.kind)},
                         {"filter", family_name(v.scenario.filter.family)},
                         {"moment_inflation", v.scenario.filter.moment_inflation},
                         {"eta", v.scenario.params.eta},
                         {"evaluation", outcome_json(v.campaign.before.totals)}};
    if (v.campaign.calibrated) {
      jv["calibration"] = {{"seed", v.campaign.calibration.seed},
                           {"runs", v.campaign.calibration.runs},
                           {"active_robot_steps", v.campaign.calibration_sums.n},
                           {"sum_walpha_trP", v.campaign.calibration_sums.A},
                           {"sum_kb_4Rwalpha_sqrt_trP", v.campaign.calibration_sums.B},
                           {"sum_Gamma1", v.campaign.calibration_sums.C},
                           {"moment_inflation", v.campaign.kappa},
                           {"applies", v.scenario.filter.family == Family::thm6
                                           ? "filter.family thm6: the PrCBF moments"
                                           : "only filter.family thm6 uses the moments; the evaluation is unchanged"}};
      jv["calibrated_evaluation"] = outcome_json(v.campaign.after.totals);
    }
    vars.push_back(jv);
  }
  j["variants"] = vars;
  j["figures"] = figures;
  write_file_atomic(out.path() / "consistency.json", j.dump(2) + "\n");
  out.commit();

  if (!opt.quiet) {
    fmt::print("{} — consistency over {} runs (seed {})\n", scenarios.front().name, scenarios.front().runs, eval_seed);
    fmt::print("{:<14} {:>9} {:>9} {:>9} {:>8} {:>11} {:>9} {:>9} {:>8} {:>10}\n", "variant", "estimator", "ANEES",
               "median", "in band", "wrong basin", "C1bar", "true", "nominal", "collisions");
    for (const auto& v : results) {
      const CampaignSummary& t = v.campaign.before.totals;
      fmt::print("{:<14} {:>9} {:>9.1f} {:>9.2f} {:>8.2f} {:>11} {:>9.4f} {:>9.4f} {:>8.3f} {:>10}\n", v.name,
                 estimator_kind_name(v.scenario.estimator.kind), t.nees.mean, t.nees.median, t.nees.fraction_in_band,
                 t.wrong_basin_steps, rate(t.c1_violation_steps, t.checked_steps),
                 rate(t.true_violation_steps, t.checked_steps), t.nominal_violation_rate,
                 fmt::format("{}/{}", t.runs_with_collision, t.runs));
    }
    fmt::print("NEES band (95%): [{:.2f}, {:.2f}] per step; 'in band': fraction of steps inside it.\n",
               results.front().campaign.before.totals.nees.band_lo,
               results.front().campaign.before.totals.nees.band_hi);
    if (opt.calibrate) {
      fmt::print("\ncalibration: seed {}, kappa from the calibration campaign, evaluated at seed {}\n", cal_seed,
                 eval_seed);
      fmt::print("{:<14} {:>9} {:>12} {:>12} {:>11} {:>11} {:>10}\n", "variant", "kappa", "C1bar before", "C1bar after",
                 "true after", "infeasible", "collisions");
      for (const auto& v : results) {
        const CampaignSummary &b = v.campaign.before.totals, &a = v.campaign.after.totals;
        fmt::print("{:<14} {:>9.2f} {:>12.4f} {:>12.4f} {:>11.4f} {:>11} {:>10}\n", v.name, v.campaign.kappa,
                   rate(b.c1_violation_steps, b.checked_steps), rate(a.c1_violation_steps, a.checked_steps),
                   rate(a.true_violation_steps, a.checked_steps),
                   fmt::format("{}->{}", b.infeasible_steps, a.infeasible_steps),
                   fmt::format("{}->{}", b.runs_with_collision, a.runs_with_collision));
      }
    }
    fmt::print("wrote {} ({:.2f} s)\n", out.target().string(), seconds);
    for (const auto& f : figures) fmt::print("  figure: {}\n", (out.target() / f).string());
  }
  return 0;
}

}  // namespace

Command add_consistency_command(CLI::App& app) {
  struct State {
    ConsistencyOptions opt;
    int runs = 0, cal_runs = 0;
    std::uint64_t seed = 0, cal_seed = 0;
    bool no_plots = false;
  };
  auto st = std::make_shared<State>();
  CLI::App* sub =
      app.add_subcommand("consistency",
                         "NEES with its chi^2 band, wrong-basin steps, achieved vs nominal Thm 6 violation rates, "
                         "moment calibration (docs/trust.md)");
  sub->add_option("scenario", st->opt.scenario, "scenario file (YAML), e.g. examples/scenarios/s52_twin_vs_ekf.yaml")
      ->required();
  sub->add_option("--variant", st->opt.variant, "run only this variant of the scenario");
  sub->add_option("--runs", st->runs, "Monte Carlo runs per campaign (default: the scenario's, at least 2)");
  sub->add_option("--seed", st->seed, "evaluation seed (default: the scenario's)")->check(seed_value());
  CLI::Option* calibrate =
      sub->add_flag("--calibrate", st->opt.calibrate,
                    "choose filter.moment_inflation on a calibration campaign and re-evaluate with it");
  sub->add_option("--calibration-runs", st->cal_runs, "runs of the calibration campaign (default: --runs)")
      ->needs(calibrate);
  sub->add_option("--calibration-seed", st->cal_seed, "seed of the calibration campaign (default: seed + 1)")
      ->check(seed_value())
      ->needs(calibrate);
  sub->add_option("--out", st->opt.out, output_dir_help("output directory"))->capture_default_str();
  sub->add_option("--threads", st->opt.threads, "worker threads (0: all cores; results do not depend on it)")
      ->capture_default_str()
      ->check(thread_count());
  sub->add_option("--set", st->opt.overrides, "override a scenario key, e.g. --set estimator.V=0.5");
  sub->add_flag("--no-plots", st->no_plots, "do not render figures");
  sub->add_flag("-q,--quiet", st->opt.quiet, "no table, no progress bar");
  return {sub, [st, sub] {
            if (sub->count("--runs")) st->opt.runs = st->runs;
            if (sub->count("--seed")) st->opt.seed = st->seed;
            if (sub->count("--calibration-runs")) st->opt.calibration_runs = st->cal_runs;
            if (sub->count("--calibration-seed")) st->opt.calibration_seed = st->cal_seed;
            st->opt.plots = !st->no_plots;
            return run_consistency(st->opt);
          }};
}

}  // namespace relsafe::cli
