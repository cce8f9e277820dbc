// `relsafe falsify` and `relsafe counterexample`: adversarial search for counterexamples to the
// thesis's inequalities, exact re-check, readable instances and their replay (docs/claims.md).
// Parses, calls relsafe::verify, writes files; no math here.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "option_parsing.hpp"
#include "output_dir.hpp"
#include "plot.hpp"
#include "progress.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/verify/claims_json.hpp"
#include "relsafe/verify/counterexample.hpp"
#include "relsafe/verify/falsifier.hpp"
#include "relsafe/verify/verify_info.hpp"
#include "relsafe/version.hpp"

namespace fs = std::filesystem;

namespace relsafe::cli {
namespace {

using namespace relsafe::verify;

std::vector<ClaimId> parse_claims(const std::string& list) {
  std::vector<ClaimId> out;
  if (list.empty()) {
    const auto all = all_claim_ids();
    return {all.begin(), all.end()};
  }
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto b = item.find_first_not_of(' '), e = item.find_last_not_of(' ');
    const std::string name = b == std::string::npos ? "" : item.substr(b, e - b + 1);
    const auto id = claim_from_name(name);
    if (!id) throw InputError("--claims", "", fmt::format("expected claim ids from: {}; got '{}'", claim_list(), name));
    if (std::find(out.begin(), out.end(), *id) == out.end()) out.push_back(*id);
  }
  if (out.empty()) throw InputError("--claims", "", "expected at least one claim id from: " + claim_list());
  return out;
}

/// Largest covariance entry (m^2): a standard deviation of 10 km, the parameter schema's length limit.
constexpr double kMaxCovariance = 1e8;

Mat2 parse_covariance(const std::string& s) {
  const std::string form = "Pxx,Pxy,Pyy of a positive semidefinite 2x2 covariance (m^2)";
  const std::vector<double> v = parse_number_list(s, "--covariance", form, {3}, -kMaxCovariance, kMaxCovariance);
  const double a = v[0], b = v[1], c = v[2];
  if (a < 0 || c < 0 || a * c - b * b < 0)
    throw InputError("--covariance", "", "expected " + form + ", got '" + s + "'");
  Mat2 P;
  P << a, b, b, c;
  return P;
}

void validate_budget(long budget) {
  if (budget < 100 || budget > 100000000)
    throw InputError("--budget", "", fmt::format("expected an integer from 100 to 100000000, got {}", budget));
}

std::string short_number(double v) { return fmt::format("{:.4g}", v); }

std::string witness_summary(const Claim& claim, const ClaimResult& r) {
  if (r.id == ClaimId::thm6_markov && r.markov)
    return fmt::format("worst case P = {} vs eta/2 = {}", short_number(r.markov->worst_case.sup),
                       short_number(r.markov->eta_half));
  if (r.witness.empty()) return "-";
  const ClaimValues<double> v = evaluate(claim, approximations(r.witness));
  std::string s;
  for (int q = 0; q < v.num_quantities; ++q) {
    const auto& name = claim.quantity_names[static_cast<std::size_t>(q)];
    if (name == "e") continue;
    const Vec2 p = v.quantities[static_cast<std::size_t>(q)];
    s += fmt::format("{}{}=({}, {})", s.empty() ? "" : " ", name, short_number(p(0)), short_number(p(1)));
  }
  return s;
}

struct FalsifyCliOptions {
  std::string params, claims, json, covariance;
  bool json_given = false;  // an empty --json is refused
  long budget = 20000;
  double time_budget = kDefaultTimeBudget;
  std::uint64_t seed = 1;
  int threads = 0;
  bool no_ipopt = false, quiet = false;
};

/// The claims a search stopped by the time budget, for the text output.
std::string timed_out_claims(const std::vector<ClaimResult>& results) {
  std::string ids;
  for (const auto& r : results)
    if (r.stopped_by == kStoppedByTime)
      ids += (ids.empty() ? "" : ", ") + fmt::format("{} (robot {})", claim_name(r.id), r.robot);
  return ids;
}

int run_falsify(const FalsifyCliOptions& o) {
  validate_budget(o.budget);
  check_time_budget("--time-budget", o.time_budget);
  if (o.threads < 0) throw InputError("--threads", "", fmt::format("expected an integer >= 0, got {}", o.threads));
  const std::vector<ClaimId> ids = parse_claims(o.claims);
  FalsifierOptions fo;
  fo.budget = o.budget;
  fo.seed = o.seed;
  fo.threads = o.threads;
  fo.use_ipopt = !o.no_ipopt;
  if (!o.covariance.empty()) fo.covariance = parse_covariance(o.covariance);
  const ParameterSet ps = load_parameter_set_or_scenario(o.params);
  if (o.json_given) check_output_file("--json", o.json);
  ProgressBar bar("falsify", !o.quiet && stderr_is_terminal());
  fo.progress = [&bar](int done, int total) { bar.update(done, total); };
  const auto t0 = std::chrono::steady_clock::now();
  fo.deadline = Deadline::after(o.time_budget);
  const std::vector<ClaimResult> results = falsify_claims(ps, ids, fo);
  bar.finish();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::vector<Claim> claims;
  for (const auto& r : results) claims.push_back(make_claim(r.id, ps, r.robot));

  if (o.json_given) {
    const nlohmann::json j = falsify_json(ps, o.params, fo, o.time_budget, results);
    write_file_atomic(o.json, j.dump(2) + "\n");
  }

  if (!o.quiet) {
    const bool robots = distinct_robots(ps).size() > 1;
    fmt::print("relsafe falsify: {} ({}), seed {}, budget {} evaluations per claim\n", ps.name, o.params, o.seed,
               o.budget);
    fmt::print("{:<18}{} {:<19} {:>14} {:>11} {:>8}  {}\n", "claim", robots ? " robot" : "", "verdict", "max violation",
               "evaluations", "seconds", "witness");
    for (std::size_t k = 0; k < results.size(); ++k) {
      const ClaimResult& r = results[k];
      const std::string viol = r.max_violation ? short_number(*r.max_violation) : "-";
      fmt::print("{:<18}{} {:<19} {:>14} {:>11} {:>8.3f}  {}\n", claim_name(r.id),
                 robots ? fmt::format(" {:>5}", r.robot) : "", verdict_name(r.verdict), viol, r.evaluations, r.seconds,
                 witness_summary(claims[k], r));
    }
    for (const auto& r : results) {
      if (r.tightest_gamma_h && !r.tightest_gamma_h->ratios.empty())
        fmt::print("{}: tightest gamma_h >= {} (largest |h(p)-h(q)|/|p-q|{} found with |p-q| >= {}){}\n",
                   claim_name(r.id), short_number(r.tightest_gamma_h->tightest),
                   r.id == ClaimId::lipschitz_squared ? "^2" : "", short_number(r.tightest_gamma_h->separations.back()),
                   r.tightest_gamma_h->grows_without_bound ? "; it grows like 1/|p-q|: no finite gamma_h" : "");
      if (r.markov) {
        const MarkovReport& m = *r.markov;
        fmt::print(
            "thm6.markov: at z* = {}: Markov bound {} (= eta/2), worst case {} ({}, {}x below), Gaussian {} "
            "(+/- {:.1e}, {}x below)\n",
            short_number(m.z), short_number(m.markov_bound), short_number(m.worst_case.sup), m.worst_case.regime,
            short_number(m.conservatism_worst_case), short_number(m.gaussian.value), m.gaussian.error_bound,
            short_number(m.conservatism_gaussian));
      }
    }
    if (const std::string late = timed_out_claims(results); !late.empty())
      fmt::print(
          "time budget ({:g} s) reached before the evaluation budget: {}; their searches are incomplete "
          "(no_violation_found there says less; falsified still has an exactly re-checked witness)\n",
          o.time_budget, late);
    fmt::print(
        "falsified: witness re-checked in exact arithmetic. no_violation_found: the search found none; "
        "not a proof.\n");
    fmt::print("{:.2f} s{}\n", seconds, o.json_given ? fmt::format(", wrote {}", o.json) : "");
  }
  return 0;
}

struct CounterexampleCliOptions {
  std::string params, claim, replay;
  bool replay_given = false;  // an empty --replay is refused
  int robot = 1;
  long budget = 20000;
  double time_budget = kDefaultTimeBudget;
  std::uint64_t seed = 1;
  double duration = 3.0;
  bool plots = true;
};

std::string replay_csv(const verify::ReplayResult& rr) {
  std::string out =
      "t,distance,x1,y1,x2,y2,v1x,v1y,v2x,v2y,pTv_1,pTv_2,cor1_rhs_1,cor1_rhs_2,estimate_constraint_1,estimate_constraint_2\n";
  for (const auto& r : rr.rows)
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r.t, r.distance, r.position[0](0),
                       r.position[0](1), r.position[1](0), r.position[1](1), r.v[0](0), r.v[0](1), r.v[1](0), r.v[1](1),
                       r.boundary_value[0], r.boundary_value[1], r.cor1_rhs[0], r.cor1_rhs[1], r.estimate_constraint[0],
                       r.estimate_constraint[1]);
  return out;
}

std::vector<std::string> replay_figures(const fs::path& dir, const verify::ReplayResult& rr, double two_R,
                                        const std::string& title) {
  std::vector<std::string> made;
  const std::string t = gp_quote(title);
  double top = two_R;
  for (const auto& r : rr.rows) top = std::max(top, r.distance);
  if (render_gnuplot(dir, "distance",
                     fmt::format("set title {} noenhanced\nset xlabel 't [s]'\nset ylabel 'true distance |p| [m]'\n"
                                 "set yrange [0:{}]\n"
                                 "plot 'replay.csv' every ::1 using 1:2 with lines lw 2 title '|p|', "
                                 "{} with lines dt 2 lw 2 lc rgb 'red' title '2R (collision below)'\n",
                                 t, 1.2 * top, two_R)))
    made.push_back("distance.png");
  if (render_gnuplot(
          dir, "boundary_condition",
          fmt::format("set title {} noenhanced\nset xlabel 't [s]'\nset ylabel 'm^2/s'\n"
                      "plot 'replay.csv' every ::1 using 1:11 with lines lw 2 title 'p^T v (robot 1)', "
                      "'replay.csv' every ::1 using 1:13 with lines lw 2 title 'w alpha (|p|^2 - 4R^2) (robot 1)', "
                      "0 with lines dt 2 lc rgb 'black' notitle\n",
                      t)))
    made.push_back("boundary_condition.png");
  if (render_gnuplot(dir, "trajectories",
                     fmt::format("set title {} noenhanced\nset xlabel 'x [m]'\nset ylabel 'y [m]'\nset size ratio -1\n"
                                 "plot 'replay.csv' every ::1 using 3:4 with lines lw 2 title 'robot 1', "
                                 "'replay.csv' every ::1 using 5:6 with lines lw 2 title 'robot 2'\n",
                                 t)))
    made.push_back("trajectories.png");
  return made;
}

int run_counterexample(const CounterexampleCliOptions& o) {
  validate_budget(o.budget);
  check_time_budget("--time-budget", o.time_budget);
  const auto id = claim_from_name(o.claim);
  if (!id) throw InputError("--claim", "", fmt::format("expected one of: {}; got '{}'", claim_list(), o.claim));
  if (o.robot != 1 && o.robot != 2) throw InputError("--robot", "", fmt::format("expected 1 or 2, got {}", o.robot));
  if (!(o.duration > 0.0 && o.duration <= 600.0))
    throw InputError("--duration", "", fmt::format("expected seconds in (0, 600], got {}", o.duration));
  const ParameterSet ps = load_parameter_set_or_scenario(o.params);
  std::unique_ptr<StagedOutputDir> out;
  if (o.replay_given)
    out = std::make_unique<StagedOutputDir>(o.replay, "--replay", "counterexample");  // validated first

  CounterexampleOptions co;
  co.search.budget = o.budget;
  co.search.seed = o.seed;
  co.search.deadline = Deadline::after(o.time_budget);
  const Counterexample cx = build_counterexample(*id, ps, o.robot, co);
  const std::string text = describe(cx, ps);
  fmt::print("{}", text);
  if (cx.search.stopped_by == kStoppedByTime)
    fmt::print("time budget ({:g} s) reached before the evaluation budget: the search is incomplete\n", o.time_budget);
  if (!cx.found) {
    if (out)
      fmt::print("nothing replayed: no counterexample (the search reported {})\n", verdict_name(cx.search.verdict));
    return 0;
  }
  if (!out) return 0;
  verify::ReplayOptions ro;
  ro.duration = o.duration;
  const verify::ReplayResult rr = replay_counterexample(cx, ps, ro);
  if (rr.rows.empty()) {
    fmt::print("{}\n", rr.summary);
    return 0;
  }
  const fs::path dir = out->path();
  write_file_atomic(dir / "counterexample.txt", text);
  write_file_atomic(dir / "scenario.yaml", rr.scenario_yaml);
  write_file_atomic(dir / "replay.csv", replay_csv(rr));
  std::vector<std::string> figures;
  if (o.plots)
    figures = replay_figures(dir, rr, 2.0 * ps.R, fmt::format("counterexample to {} on {}", claim_name(*id), ps.name));
  nlohmann::json j = counterexample_json(cx, ps, o.params, o.seed, o.budget, o.time_budget);
  j["replay"] = {{"summary", rr.summary},
                 {"min_distance", rr.min_distance},
                 {"time_below_2R", rr.time_below_2R < 0 ? nlohmann::json(nullptr) : nlohmann::json(rr.time_below_2R)},
                 {"collision", rr.collision},
                 {"boundary_condition_failed", rr.boundary_condition_failed},
                 {"max_boundary_value", rr.max_boundary_value},
                 {"start_scale", rr.start_scale},
                 {"duration", o.duration},
                 {"files", {"counterexample.txt", "scenario.yaml", "replay.csv"}},
                 {"figures", figures}};
  write_file_atomic(dir / "counterexample.json", j.dump(2) + "\n");
  out->commit();
  fmt::print("replay: {}\n", rr.summary);
  fmt::print("wrote {} (scenario.yaml re-runs with `relsafe simulate`)\n", out->target().string());
  if (o.plots && figures.empty())
    fmt::print("figures skipped: gnuplot not found (the .gp scripts are in the output directory)\n");
  for (const auto& f : figures) fmt::print("  figure: {}\n", (out->target() / f).string());
  return 0;
}

}  // namespace

Command add_falsify_command(CLI::App& app) {
  auto st = std::make_shared<FalsifyCliOptions>();
  CLI::App* sub =
      app.add_subcommand("falsify", "search for counterexamples to the thesis's inequalities (docs/claims.md)");
  sub->add_option("params", st->params, "parameter set or scenario (YAML), e.g. examples/params/example1.yaml")
      ->required();
  sub->add_option("--claims", st->claims, "comma-separated claim ids (default: all): " + claim_list());
  sub->add_option("--budget", st->budget, "claim evaluations per claim")->capture_default_str();
  sub->add_option("--seed", st->seed, "seed; recorded in the JSON (same seed, same result for any --threads)")
      ->capture_default_str()
      ->check(seed_value());
  sub->add_option("--json", st->json, "write the results as JSON (schema in docs/claims.md)");
  sub->add_option("--threads", st->threads, "worker threads (0: all cores)")
      ->capture_default_str()
      ->check(thread_count());
  sub->add_option("--covariance", st->covariance, "thm6.markov: estimate position covariance Pxx,Pxy,Pyy");
  sub->add_option("--time-budget", st->time_budget,
                  "wall-clock safety net in seconds for all claims (the evaluation budget decides unless this binds)")
      ->capture_default_str();
  sub->add_flag("--no-ipopt", st->no_ipopt, "skip the Ipopt refinement");
  sub->add_flag("-q,--quiet", st->quiet, "no table, no progress bar");
  return {sub, [st, sub] {
            st->json_given = sub->count("--json") > 0;
            return run_falsify(*st);
          }};
}

Command add_counterexample_command(CLI::App& app) {
  auto st = std::make_shared<CounterexampleCliOptions>();
  CLI::App* sub = app.add_subcommand("counterexample",
                                     "a small exact counterexample to a claim (like Example 1), optionally replayed");
  sub->add_option("params", st->params, "parameter set or scenario (YAML)")->required();
  sub->add_option("--claim", st->claim, "claim id: " + claim_list())->required();
  sub->add_option("--robot", st->robot, "robot whose w_i, gamma_i are used (1 or 2)")->capture_default_str();
  sub->add_option("--replay", st->replay, output_dir_help("output directory for a two-robot replay with figures"));
  sub->add_option("--duration", st->duration, "replay duration in seconds")->capture_default_str();
  sub->add_option("--budget", st->budget, "claim evaluations of the search")->capture_default_str();
  sub->add_option("--seed", st->seed, "seed of the search")->capture_default_str()->check(seed_value());
  sub->add_option("--time-budget", st->time_budget,
                  "wall-clock safety net in seconds (the evaluation budget decides unless this binds)")
      ->capture_default_str();
  auto no_plots = std::make_shared<bool>(false);
  sub->add_flag("--no-plots", *no_plots, "do not render figures");
  return {sub, [st, sub, no_plots] {
            st->plots = !*no_plots;
            st->replay_given = sub->count("--replay") > 0;
            return run_counterexample(*st);
          }};
}

}  // namespace relsafe::cli
