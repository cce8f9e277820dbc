// `relsafe observability PARAMS.yaml`: observability maps of the parameter set's tag layout, exact
// degeneracy flags, the least informative pose found by the adversarial search, and optionally a
// layout comparison (--layouts) and the joint tag-and-pose search (--search). Holds no math.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>
#include <thread>

#include "commands.hpp"
#include "observability_report.hpp"
#include "option_parsing.hpp"
#include "output_dir.hpp"
#include "plot.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/verify/degeneracy.hpp"
#include "relsafe/verify/observability.hpp"
#include "relsafe/verify/sensor_geometry.hpp"
#include "relsafe/verify/verify_info.hpp"
#include "relsafe/version.hpp"
#include "twin_report.hpp"  // mirror-twin maps (docs/trust.md)

namespace fs = std::filesystem;

namespace relsafe::cli {
namespace {

struct ObservabilityOptions {
  std::string params;
  std::string grid;  ///< --grid SPEC
  std::string out = "out/observability";
  std::vector<std::string> overrides;  ///< --set key=value (parameter-set keys)
  int threads = 0;
  double rank_tol = verify::kDefaultRankTolerance;
  std::string layouts;  ///< --layouts FILE
  bool search = false;  ///< --search: joint tag-and-pose search
  std::uint64_t seed = 1;
  int starts = 32;
  double time_budget = kDefaultTimeBudget;  ///< --time-budget: wall-clock safety net of the searches
  double reach = 0.25;
  double min_separation = 0.1;
  double margin = 0.05;
  bool plots = true;
  bool quiet = false;
  bool twin = true;         ///< mirror-twin maps (docs/trust.md); --no-twin turns them off
  std::string twin_motion;  ///< --twin-motion "vx,vy,omega[,vx2,vy2,omega2]"
};

/// Default grid: x, y over ±rho_max/2 (161 points each), 8 headings 0..315 deg.
verify::MapGrid default_grid(const ParameterSet& ps) {
  verify::MapGrid g;
  const double h = 0.5 * ps.rho_max;
  g.x = {-h, h, 161};
  g.y = {-h, h, 161};
  g.psi_deg = {0.0, 315.0, 8};
  return g;
}

void validate(const ObservabilityOptions& o) {
  parse_twin_motion(o.twin_motion);  // refused before any work
  if (!(o.rank_tol > 0.0 && o.rank_tol < 1.0))
    throw InputError("--rank-tol", "", fmt::format("expected a relative tolerance in (0, 1), got {:g}", o.rank_tol));
  if (o.threads < 0 || o.threads > 1024)
    throw InputError("--threads", "", fmt::format("expected 0 (all cores) to 1024 threads, got {}", o.threads));
  if (o.starts < 1 || o.starts > 100000)
    throw InputError("--starts", "", fmt::format("expected 1 to 100000 search starts, got {}", o.starts));
  check_time_budget("--time-budget", o.time_budget);
  if (!(o.reach > 0.0 && o.reach < 10.0))
    throw InputError("--reach", "", fmt::format("expected a tag reach in (0, 10) m, got {:g}", o.reach));
  if (!(o.min_separation >= 0.0 && o.min_separation <= 2.0 * o.reach))
    throw InputError(
        "--min-separation", "",
        fmt::format("expected a separation from 0 to 2 x reach = {:g} m, got {:g}", 2 * o.reach, o.min_separation));
  if (!(o.margin >= 0.0 && o.margin < 10.0))
    throw InputError("--margin", "", fmt::format("expected a collinearity margin in [0, 10) m, got {:g}", o.margin));
}

std::string tag_list(const TagMatrix& T) {
  std::string s;
  for (Eigen::Index i = 0; i < T.cols(); ++i) s += fmt::format("{}({:g}, {:g})", i ? " " : "", T(0, i), T(1, i));
  return s;
}

std::string pose_text(const RelState& x) {
  return fmt::format("p = ({:.3f}, {:.3f}) m, |p| = {:.3f} m, psi12 = {:.2f} deg", x(0), x(1), x.head<2>().norm(),
                     x(2) * kRadToDeg);
}

nlohmann::json stats_json(const verify::MapStatistics& st, const verify::ObservabilityMap& m) {
  const RelState x = st.cells ? m.pose(st.argmin) : RelState::Zero();
  return {{"cells", st.cells},
          {"rank_deficient", st.rank_deficient},
          {"all_collinear", st.all_collinear},
          {"three_collinear", st.three_collinear},
          {"coincident", st.coincident},
          {"min_lambda1", json_number(st.min_lambda1)},
          {"min_lambda1_at", {{"x", x(0)}, {"y", x(1)}, {"psi_deg", x(2) * kRadToDeg}}},
          {"median_lambda1", json_number(st.median_lambda1)},
          {"median_crlb_position", json_number(st.median_crlb_position)},
          {"p95_crlb_position", json_number(st.p95_crlb_position)},
          {"max_condition", json_number(st.max_condition)}};
}

int run_observability(const ObservabilityOptions& opt) {
  validate(opt);
  const ParameterSet ps = load_parameter_set(opt.params, opt.overrides);
  const verify::MapGrid grid = verify::parse_grid_spec(opt.grid, default_grid(ps));
  verify::LayoutSet layouts;
  if (!opt.layouts.empty()) layouts = verify::load_layout_set(opt.layouts);
  StagedOutputDir out(opt.out, "--out", "observability");  // all input validated before anything is written

  const verify::RangeVariance var = verify::range_variance(ps.range_noise);
  const TagLayout layout = ps.layout_for(0);
  const double two_R = 2.0 * ps.R;
  const int threads =
      opt.threads > 0 ? opt.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  verify::MapOptions mo;
  mo.threads = threads;
  mo.rank_tolerance = opt.rank_tol;

  const auto t0 = std::chrono::steady_clock::now();
  const verify::ObservabilityMap map = verify::compute_observability_map(layout, var.value, grid, mo);
  const double map_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const verify::WorstOverHeading worst = verify::worst_over_heading(map);
  const verify::MapStatistics stats = verify::map_statistics(map, two_R, ps.rho_max);

  verify::GeometrySearchOptions so;
  so.r_min = two_R;
  so.r_max = ps.rho_max;
  so.seed = opt.seed;
  so.starts = opt.starts;
  so.threads = threads;
  so.rank_tolerance = opt.rank_tol;
  so.deadline = verify::Deadline::after(opt.time_budget);  // one safety net for every search of the command
  verify::LayoutComparisonOptions co;
  co.grid = grid;
  co.r_min = two_R;
  co.r_max = ps.rho_max;
  co.map = mo;
  co.search = so;
  // The parameter set's own layout: the adversarial pose search, started from the map's worst cells.
  verify::LayoutSet own;
  own.name = ps.name;
  own.layouts.push_back({"parameter set", "sensors.tags1 / sensors.tags2", layout});
  const std::vector<verify::LayoutScore> own_score = verify::compare_layouts(own, var.value, co);
  const verify::GeometryWitness& adversarial = own_score.front().adversarial;

  // Files: grid, worst case, flags.
  write_file_atomic(out.path() / "grid.csv", observability_grid_csv(map));
  write_file_atomic(out.path() / "worst.csv", observability_worst_csv(map, worst));
  write_file_atomic(out.path() / "flags.json", observability_flags_json(map).dump(1) + "\n");

  std::vector<std::string> figures;
  std::vector<const verify::ObservabilityMap*> one{&map};
  if (opt.plots) figures = write_observability_figures(out.path(), ps.name, map, two_R, lambda_colour_range(one));

  // Layout comparison.
  std::vector<verify::LayoutScore> scores;
  nlohmann::json layouts_json = nullptr;
  if (!opt.layouts.empty()) {
    std::vector<verify::ObservabilityMap> maps;
    scores = verify::compare_layouts(layouts, var.value, co, &maps);
    std::vector<std::string> lf;
    if (opt.plots) {
      lf = write_layout_comparison(out.path() / "layouts", ps.name + ", " + layouts.name, scores, maps, two_R);
    } else {
      write_layout_comparison(out.path() / "layouts", ps.name + ", " + layouts.name, scores, {}, two_R);
    }
    for (const auto& f : lf) figures.push_back("layouts/" + f);
    nlohmann::json arr = nlohmann::json::array();
    for (const auto& sc : scores)
      arr.push_back(
          {{"name", sc.layout.name},
           {"description", sc.layout.description},
           {"layout", layout_json(sc.layout.layout)},
           {"layout_properties", sc.structural.notes},
           {"grid", stats_json(sc.stats, maps.empty() ? map : maps[static_cast<std::size_t>(&sc - scores.data())])},
           {"adversarial", witness_json(sc.adversarial)},
           {"search_stopped_by", sc.search_stopped_by}});
    layouts_json = {{"file", opt.layouts}, {"name", layouts.name}, {"table", "layouts/layouts.csv"}, {"layouts", arr}};
  }

  // Joint adversarial search over tags and poses.
  nlohmann::json search_json = nullptr;
  verify::GeometrySearchResult joint;
  if (opt.search) {
    verify::GeometrySearchOptions js = so;
    js.search_layout = true;
    js.tags_self = static_cast<int>(layout.self.cols());
    js.tags_other = static_cast<int>(layout.other.cols());
    js.reach = opt.reach;
    js.min_separation = opt.min_separation;
    js.collinearity_margin = opt.margin;
    js.keep = 5;
    joint = verify::search_sensor_geometry(layout, var.value, js);
    nlohmann::json best = nlohmann::json::array();
    for (const auto& w : joint.best) best.push_back(witness_json(w));
    search_json = {{"algorithm", joint.algorithm},
                   {"seed", opt.seed},
                   {"starts", opt.starts},
                   {"starts_run", joint.starts_run},
                   {"stopped_by", joint.stopped_by},
                   {"evaluations", joint.evaluations},
                   {"objective", "lambda_min of H^T V^-1 H (the EKF's measurement Jacobian (4.28))"},
                   {"variables", "tag positions of both robots within reach of the body origin, relative pose"},
                   {"constraints",
                    {{"reach", opt.reach},
                     {"min_separation", opt.min_separation},
                     {"collinearity_margin", opt.margin},
                     {"distance", {two_R, ps.rho_max}}}},
                   {"best", best}};
    write_file_atomic(out.path() / "search.json", search_json.dump(2) + "\n");
  }

  nlohmann::json twin_json = nullptr;
  std::string twin_summary;
  if (opt.twin) {
    TwinSectionOptions to;
    to.motion = parse_twin_motion(opt.twin_motion);
    const TwinSection ts = write_twin_section(out.path(), ps, grid, var.value, threads, opt.plots, to);
    twin_json = ts.json;
    twin_summary = ts.summary;
    for (const auto& f : ts.figures) figures.push_back(f);
  }

  nlohmann::json slices = nlohmann::json::array();
  for (int s = 0; s < grid.psi_deg.n; ++s) {
    const verify::MapStatistics slice = verify::map_statistics(map, two_R, ps.rho_max, s);
    slices.push_back({{"psi_deg", grid.psi_deg.at(s)},
                      {"min_lambda1", json_number(slice.min_lambda1)},
                      {"rank_deficient", slice.rank_deficient},
                      {"figure", opt.plots ? slice_figure_name(grid.psi_deg.at(s)) + ".png" : ""}});
  }

  nlohmann::json j;
  j["tool"] = "relsafe";
  j["version"] = kVersion;
  j["command"] = "observability";
  j["backends"] = verify::backend_versions();
  j["parameter_set"] = {{"name", ps.name}, {"file", ps.source}};
  j["overrides"] = opt.overrides;
  j["layout"] = layout_json(layout);
  j["layout_properties"] = verify::layout_degeneracy(layout).notes;
  j["range_variance"] = {{"value", var.value}, {"unit_fallback", var.unit_fallback}, {"source", var.description}};
  j["information"] = "I = H^T V^-1 H, H = relative_range_jacobian (4.28), V = sigma^2 I";
  j["grid"] = {{"spec", verify::format_grid_spec(grid)},
               {"x", {grid.x.lo, grid.x.hi, grid.x.n}},
               {"y", {grid.y.lo, grid.y.hi, grid.y.n}},
               {"psi_deg", {grid.psi_deg.lo, grid.psi_deg.hi, grid.psi_deg.n}},
               {"poses", grid.size()}};
  j["rank_tolerance"] = opt.rank_tol;
  j["region"] = {{"r_min", two_R}, {"r_max", ps.rho_max}, {"note", "statistics over 2R <= |p| <= rho_max"}};
  j["statistics"] = stats_json(stats, map);
  j["slices"] = slices;
  j["seed"] = opt.seed;
  j["adversarial_pose"] = witness_json(adversarial);
  j["adversarial_pose"]["stopped_by"] = own_score.front().search_stopped_by;
  j["time_budget"] = opt.time_budget;
  j["layouts"] = layouts_json;
  j["search"] = search_json;
  j["twin"] = twin_json;
  j["files"] = {"grid.csv", "worst.csv", "flags.json"};
  j["figures"] = figures;
  write_file_atomic(out.path() / "observability.json", j.dump(2) + "\n");
  out.commit();

  if (!opt.quiet) {
    fmt::print("relsafe observability: {} ({})\n", ps.name, ps.source);
    fmt::print("layout: robot 1 tags {}; robot 2 tags {}\n", tag_list(layout.self), tag_list(layout.other));
    for (const auto& note : verify::layout_degeneracy(layout).notes) fmt::print("  note: {}\n", note);
    fmt::print("V = sigma^2 I: {}\n", var.description);
    fmt::print(
        "grid: x {:g}..{:g} ({}), y {:g}..{:g} ({}), psi {:g}..{:g} deg ({}) = {} poses, {:.3f} s on {} thread(s)\n",
        grid.x.lo, grid.x.hi, grid.x.n, grid.y.lo, grid.y.hi, grid.y.n, grid.psi_deg.lo, grid.psi_deg.hi,
        grid.psi_deg.n, grid.size(), map_seconds, threads);
    fmt::print("region 2R = {:g} m <= |p| <= rho_max = {:g} m: {} poses\n", two_R, ps.rho_max, stats.cells);
    fmt::print("{:>10} {:>14} {:>9}\n", "psi [deg]", "min lambda1", "rank < 3");
    for (const auto& s : slices)
      fmt::print("{:>10g} {:>14.4g} {:>9}\n", s["psi_deg"].get<double>(),
                 s["min_lambda1"].is_null() ? std::nan("") : s["min_lambda1"].get<double>(),
                 s["rank_deficient"].get<std::size_t>());
    fmt::print(
        "median lambda1 {:.4g}; median position CRLB {:.3g} m (95th percentile {:.3g} m); rank < 3 at {} poses\n",
        stats.median_lambda1, stats.median_crlb_position, stats.p95_crlb_position, stats.rank_deficient);
    fmt::print(
        "exact flags (CGAL): {} all collinear, {} three collinear, {} coincident (region); all flagged poses in "
        "flags.json\n",
        stats.all_collinear, stats.three_collinear, stats.coincident);
    fmt::print(
        "adversarial pose search (seed {}): lambda_min = {:.3g} at {} (rank {}, width of the tag strip {:.2g} m)\n",
        opt.seed, adversarial.objective, pose_text(adversarial.pose), adversarial.rank, adversarial.collinearity_width);
    std::vector<std::string> late;
    if (own_score.front().search_stopped_by == verify::kStoppedByTime) late.push_back("adversarial pose search");
    for (const auto& sc : scores)
      if (sc.search_stopped_by == verify::kStoppedByTime) late.push_back("layout " + sc.layout.name);
    if (opt.search && joint.stopped_by == verify::kStoppedByTime)
      late.push_back(fmt::format("joint search ({} of {} starts)", joint.starts_run, opt.starts));
    if (!late.empty())
      fmt::print(
          "time budget ({:g} s) reached: {} stopped before all their starts; the least informative pose "
          "found is an upper bound on the worst case\n",
          opt.time_budget, fmt::join(late, ", "));
    fmt::print("{}", twin_summary);
    if (!scores.empty()) fmt::print("\nlayouts ({}):\n{}", opt.layouts, layout_comparison_table(scores));
    if (opt.search && !joint.best.empty()) {
      const auto& w = joint.best.front();
      fmt::print(
          "\njoint tag-and-pose search (seed {}, {} starts, {} evaluations; reach {:g} m, separation {:g} m, "
          "margin {:g} m):\n  least informative: lambda_min = {:.3g} at {}\n  tags1 {}; tags2 {}\n",
          opt.seed, opt.starts, joint.evaluations, opt.reach, opt.min_separation, opt.margin, w.objective,
          pose_text(w.pose), tag_list(w.layout.self), tag_list(w.layout.other));
    }
    fmt::print("wrote {}\n", out.target().string());
    if (opt.plots && figures.empty())
      fmt::print("figures skipped: gnuplot not found (the .gp scripts are in the output directory)\n");
    for (const auto& f : figures) fmt::print("  figure: {}\n", (out.target() / f).string());
  }
  return 0;
}

}  // namespace

Command add_observability_command(CLI::App& app) {
  struct State {
    ObservabilityOptions opt;
    bool no_plots = false;
    bool no_twin = false;
  };
  auto st = std::make_shared<State>();
  CLI::App* sub = app.add_subcommand(
      "observability", "observability maps of the tag layout: information H^T V^-1 H, rank, exact degeneracy flags");
  sub->add_option("params", st->opt.params, "parameter set (YAML), e.g. examples/params/thesis-4.4.yaml")->required();
  sub->add_option("--grid", st->opt.grid,
                  "grid 'x=LO:HI:N,y=LO:HI:N,psi=LO:HI:N' (psi in degrees; default x, y over +-rho_max/2 with 161 "
                  "points, psi=0:315:8)");
  sub->add_option("--out", st->opt.out, output_dir_help("output directory"))->capture_default_str();
  sub->add_option("--set", st->opt.overrides,
                  "override a parameter-set key, e.g. --set sensors.tags2=[[0,0.2],[0,-0.2]]");
  sub->add_option("--threads", st->opt.threads, "worker threads (0: all cores; results do not depend on it)")
      ->capture_default_str()
      ->check(thread_count());
  sub->add_option("--rank-tol", st->opt.rank_tol, "numerical rank: eigenvalues above tol * lambda_max count")
      ->capture_default_str();
  sub->add_option("--layouts", st->opt.layouts, "compare the tag layouts of this file (examples/layouts/*.yaml)");
  sub->add_flag("--search", st->opt.search, "also search tag positions and poses jointly for the least informative");
  sub->add_option("--seed", st->opt.seed, "seed of the adversarial searches (recorded in observability.json)")
      ->capture_default_str()
      ->check(seed_value());
  sub->add_option("--starts", st->opt.starts, "random starts of each search (at most 100000)")->capture_default_str();
  sub->add_option("--time-budget", st->opt.time_budget,
                  "wall-clock safety net in seconds for all the searches (the starts decide unless this binds)")
      ->capture_default_str();
  sub->add_option("--reach", st->opt.reach, "--search: tags within this distance of the body origin [m]")
      ->capture_default_str();
  sub->add_option("--min-separation", st->opt.min_separation, "--search: between two tags of one robot [m]")
      ->capture_default_str();
  sub->add_option("--margin", st->opt.margin,
                  "--search: only configurations whose tags span a strip at least this wide [m] (0: allow collinear)")
      ->capture_default_str();
  sub->add_flag("--no-plots", st->no_plots, "do not render figures");
  sub->add_flag("-q,--quiet", st->opt.quiet, "no terminal summary");
  sub->add_flag("--no-twin", st->no_twin, "skip the mirror-twin maps (docs/trust.md)");
  sub->add_option("--twin-motion", st->opt.twin_motion,
                  "known body twists for the twin separation map: 'vx,vy,omega' of robot 1 (default 0,0.2,0) or "
                  "'vx,vy,omega,vx2,vy2,omega2'");
  return {sub, [st] {
            st->opt.plots = !st->no_plots;
            st->opt.twin = !st->no_twin;
            return run_observability(st->opt);
          }};
}

}  // namespace relsafe::cli
