#include "simulate_command.hpp"

#include "commands.hpp"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <memory>

#include "option_parsing.hpp"
#include "output_dir.hpp"
#include "progress.hpp"
#include "relsafe/sim/input_error.hpp"
#include "simulation_report.hpp"
#include "observability_report.hpp"  // the observability Gramian along each run (relsafe::verify)

namespace fs = std::filesystem;

namespace relsafe::cli {

int run_simulate(const SimulateOptions& opt) {
  ScenarioLoadOptions load;
  load.overrides = opt.overrides;
  load.filter = opt.filter;
  load.only_variant = opt.variant;
  if (!opt.filter.empty() && !family_from_name(opt.filter))
    throw InputError("--filter", "", "expected one of " + family_list() + ", got '" + opt.filter + "'");
  if (opt.runs && (*opt.runs < 1 || *opt.runs > 1000000))
    throw InputError("--runs", "", fmt::format("expected an integer from 1 to 1000000, got {}", *opt.runs));
  std::vector<Scenario> scenarios = load_scenario(opt.scenario, load);
  if (opt.gramian_window < 0 || opt.gramian_window > 100000)
    throw InputError("--gramian-window", "",
                     fmt::format("expected 0 (off) to 100000 steps, got {}", opt.gramian_window));
  const GramianReportOptions gramian{opt.gramian_window, opt.gramian_poor};
  if (robot_count(scenarios.front()) != 2) {  // the two-robot files: the UWB log and the Gramian along a run
    if (opt.logs)
      throw InputError("--log", "",
                       fmt::format("expected a two-robot scenario (UWB logs hold one pair; {} has {} robots)",
                                   opt.scenario, robot_count(scenarios.front())));
    if (gramian.window > 0)
      throw InputError("--gramian-window", "",
                       fmt::format("expected 0 for a scenario of more than two robots ({} has {})", opt.scenario,
                                   robot_count(scenarios.front())));
  }

  StagedOutputDir out(opt.out, "--out", "simulate");  // validated before any simulation starts
  const bool show_progress = !opt.quiet && stderr_is_terminal();
  std::vector<VariantResult> results;
  VariantOutputOptions vo;
  vo.series = opt.series;
  vo.logs = opt.logs;
  vo.final_dir = out.target();
  if (gramian.window > 0) vo.extra_key = "gramian";
  const auto t0 = std::chrono::steady_clock::now();
  for (Scenario& sc : scenarios) {
    if (opt.runs) sc.runs = *opt.runs;
    if (opt.seed) sc.seed = *opt.seed;
    VariantResult vr;
    vr.dir_name = variant_name(sc);
    ProgressBar bar(vr.dir_name, show_progress);
    CampaignOptions co;
    co.runs = sc.runs;
    co.seed = sc.seed;
    co.threads = opt.threads;
    co.progress = [&bar](int done, int total) { bar.update(done, total); };
    vr.scenario = std::move(sc);
    if (gramian.window > 0)
      vo.extra = [&](int k, const std::vector<StepRecord>& steps, RunFigureFacts* run0) {
        return write_run_gramian(out.path(), vr.dir_name, vr.scenario, k, steps, gramian, run0);
      };
    run_variant(out.path(), vr, co, vo);
    bar.finish();
    results.push_back(std::move(vr));
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::vector<std::string> figures;
  if (opt.plots) figures = write_figures(out.path(), results);
  if (opt.plots)
    for (const auto& f : write_gramian_figures(out.path(), results, gramian)) figures.push_back(f);

  const Scenario& first = results.front().scenario;
  nlohmann::json j = simulation_summary_json(opt.scenario, opt.overrides, first);
  for (const auto& v : results) {
    nlohmann::json entry = variant_summary_json(v.dir_name, v.scenario, v.campaign.totals, v.series, v.run_json);
    entry["runs_table"] = v.dir_name + "/runs.csv";
    j["variants"].push_back(std::move(entry));
  }
  j["figures"] = figures;
  if (gramian.window > 0)
    j["gramian"] = {{"window_steps", gramian.window},
                    {"definition",
                     "W = sum_j Phi_j^T H_j^T V^-1 H_j Phi_j over the window ending at each step, "
                     "Phi from (4.26) with the applied inputs, H (4.28) at the true relative state, "
                     "V = sigma^2 I from sensors.range_noise"},
                    {"poor_threshold", gramian.poor_threshold >= 0.0 ? nlohmann::json(gramian.poor_threshold)
                                                                     : nlohmann::json("1/gamma_i^2 per robot")}};
  write_file_atomic(out.path() / "summary.json", j.dump(2) + "\n");
  out.commit();

  if (!opt.quiet) {
    fmt::print("{} — {}\n", first.name, first.description);
    fmt::print("{:<12} {:>5} {:>10} {:>9} {:>9} {:>11} {:>8} {:>10} {:>7} {:>12}\n", "variant", "runs", "collisions",
               "min dist", "mean min", "infeasible", "at goal", "near |e|", "NEES", "wrong basin");
    for (const auto& v : results) {
      const CampaignSummary& t = v.campaign.totals;
      fmt::print("{:<12} {:>5} {:>10} {:>9.3f} {:>9.3f} {:>11} {:>8} {:>10.3f} {:>7.2f} {:>12}\n", v.dir_name, t.runs,
                 fmt::format("{}/{}", t.runs_with_collision, t.runs), t.min_distance, t.mean_min_distance,
                 t.infeasible_steps, fmt::format("{}/{}", t.runs_reached_goal, t.runs), t.max_near_pos_error,
                 t.mean_nees, t.wrong_basin_steps);
    }
    if (robot_count(first) > 2) {
      fmt::print("{:<12} {:>7} {:>16} {:>14} {:>12} {:>14}\n", "variant", "robots", "collision pairs", "at goal",
                 "deadlocked", "moments < set");
      for (const auto& v : results) {
        const CampaignSummary& t = v.campaign.totals;
        fmt::print("{:<12} {:>7} {:>16} {:>14} {:>12} {:>14}\n", v.dir_name, t.robots, t.collision_pairs,
                   fmt::format("{}/{}", t.robots_at_goal, t.robots * t.runs), t.deadlocked_robots,
                   t.moments_below_set_steps);
      }
    }
    fmt::print(
        "collision: true distance < 2R = {:g} m; 'collisions' counts runs with at least one such step.\n"
        "near |e|: largest estimation error while closer than the activation range (the empirical gamma).\n"
        "wrong basin: robot-steps whose estimate is nearer the mirror twin of the truth (docs/trust.md).\n",
        2.0 * first.params.R);
    fmt::print("wrote {} ({} variant(s), {:.2f} s)\n", out.target().string(), results.size(), seconds);
    if (opt.plots && figures.empty())
      fmt::print("figures skipped: gnuplot not found (the .gp scripts are in the output directory)\n");
    for (const auto& f : figures) fmt::print("  figure: {}\n", (out.target() / f).string());
    if (gramian.window > 0) {
      fmt::print(
          "observability Gramian over {} steps (run 0; poor: lambda_min(W) below the threshold; listed: poor "
          "while within the activation range):\n",
          gramian.window);
      for (std::size_t v = 0; v < results.size(); ++v) {
        if (results[v].run_json.empty()) continue;
        for (const auto& r : results[v].run_json.front()["gramian"]["robots"]) {
          std::string list;  // the poor runs while the robots were within the activation range
          int shown = 0;
          for (const auto& w : r["poor"]) {
            if (!w["near"].get<bool>()) continue;
            if (shown++ == 4) {
              list += ", ...";
              break;
            }
            list += fmt::format("{}{:.2f}-{:.2f} s (min {:.3g} at {:.2f} s)", list.empty() ? "" : ", ",
                                w["from"].get<double>(), w["to"].get<double>(), w["min_lambda_min"].get<double>(),
                                w["at"].get<double>());
          }
          fmt::print("  {:<12} robot {}: threshold {:.3g}: {} poor of {} windows, {} within {:g} m{}{}\n",
                     results[v].dir_name, r["robot"].get<int>(), r["poor_threshold"].get<double>(),
                     r["poor_windows"].get<int>(), r["windows"].get<std::size_t>(), r["poor_windows_near"].get<int>(),
                     r["activation_range"].get<double>(), list.empty() ? "" : ": ", list);
        }
      }
    }
  }
  return 0;
}

Command add_simulate_command(CLI::App& app) {
  struct State {
    SimulateOptions opt;
    int runs = 0;
    std::uint64_t seed = 0;
    std::string series = std::to_string(kDefaultSeries);
    bool no_plots = false;
  };
  auto st = std::make_shared<State>();
  CLI::App* sub =
      app.add_subcommand("simulate", "closed-loop simulation / Monte Carlo of a scenario (two robots or a swarm)");
  sub->add_option("scenario", st->opt.scenario, "scenario file (YAML), e.g. examples/scenarios/s442_cor1_vs_prop2.yaml")
      ->required();
  sub->add_option("--filter", st->opt.filter, "run only this filter family: " + family_list());
  sub->add_option("--variant", st->opt.variant, "run only this variant of the scenario");
  sub->add_option("--runs", st->runs, "number of Monte Carlo runs (default: the scenario's)");
  sub->add_option("--seed", st->seed, "campaign seed (default: the scenario's); run k uses run_seed(seed, k)")
      ->check(seed_value());
  sub->add_option("--out", st->opt.out, output_dir_help("output directory"))->capture_default_str();
  sub->add_option("--threads", st->opt.threads, "worker threads (0: all cores; results do not depend on it)")
      ->capture_default_str()
      ->check(thread_count());
  sub->add_option("--set", st->opt.overrides, "override a scenario key, e.g. --set params.safety.gamma=[0.4,0.4]");
  sub->add_flag("--no-plots", st->no_plots, "do not render figures");
  sub->add_option("--gramian-window", st->opt.gramian_window,
                  "record the observability Gramian over this many steps per step (0: off; docs/observability.md)")
      ->capture_default_str();
  sub->add_option("--gramian-poor", st->opt.gramian_poor,
                  "a window is poor when lambda_min(W) is below this (default 1/gamma_i^2 of each robot)")
      ->check(number_in(0.0, 1e12));
  sub->add_option("--series", st->series,
                  "runs (the first N, or all) with a time series runs/run_NNN.csv and a summary.json entry; every run "
                  "has a row in runs.csv")
      ->capture_default_str();
  sub->add_flag(
      "--log", st->opt.logs,
      "also write the UWB log of each run with a time series (<variant>/logs/run_NNN.uwb.csv) for relsafe replay");
  sub->add_flag("-q,--quiet", st->opt.quiet, "no table, no progress bar");
  return {sub, [st, sub] {
            if (sub->count("--runs")) st->opt.runs = st->runs;
            if (sub->count("--seed")) st->opt.seed = st->seed;
            st->opt.series = static_cast<int>(parse_count("--series", st->series, 0, 1000000, 1000000));
            st->opt.plots = !st->no_plots;
            return run_simulate(st->opt);
          }};
}

}  // namespace relsafe::cli
