#include "simulation_report.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <optional>
#include <sstream>

#include "output_dir.hpp"
#include "plot.hpp"
#include "streamed_file.hpp"
#include "relsafe/sim/uwb_log.hpp"

namespace fs = std::filesystem;

namespace relsafe::cli {
namespace {

std::vector<std::string> csv_columns(const Scenario& sc) {
  std::vector<std::string> cols = {"t",        "x1",    "y1",    "psi1",     "x2",       "y2",        "psi2",
                                   "distance", "p12x",  "p12y",  "psi12",    "p12x_hat", "p12y_hat",  "psi12_hat",
                                   "p21x",     "p21y",  "psi21", "p21x_hat", "p21y_hat", "psi21_hat", "err1",
                                   "err2",     "nees1", "nees2", "trP1",     "trP2"};
  const int n1 = static_cast<int>(sc.params.tags1.cols()), n2 = static_cast<int>(sc.params.tags2.cols());
  for (int m = 0; m < n2; ++m)
    for (int n = 0; n < n1; ++n) cols.push_back(fmt::format("range_{}_{}", n + 1, n1 + m + 1));
  for (const char* c : {"vref1x", "vref1y", "v1x", "v1y", "vref2x", "vref2y", "v2x", "v2y", "constraint1",
                        "constraint2", "active1", "active2", "infeasible1", "infeasible2"})
    cols.emplace_back(c);
  // Trust (docs/trust.md): wrong basin and truth-basin weight per state; enforced hypotheses, the true
  // constraint and the event C̄₁ per applied input.
  for (const char* c :
       {"wrong1", "wrong2", "wtrue1", "wtrue2", "hyp1", "hyp2", "true_constraint1", "true_constraint2", "c1_1", "c1_2"})
    cols.emplace_back(c);
  return cols;
}

int column_index(const Scenario& sc, const std::string& name) {  // 1-based, for gnuplot
  const auto cols = csv_columns(sc);
  for (std::size_t i = 0; i < cols.size(); ++i)
    if (cols[i] == name) return static_cast<int>(i) + 1;
  throw std::logic_error("no CSV column " + name);
}

std::string fig_path(const std::string& variant_dir, const std::string& file) { return variant_dir + "/" + file; }

}  // namespace

namespace {

std::string csv_header(const Scenario& sc) {
  std::string out;
  const auto cols = csv_columns(sc);
  for (std::size_t i = 0; i < cols.size(); ++i) out += (i ? "," : "") + cols[i];
  return out + '\n';
}

/// One row of a run CSV; the final state has no input, so its input columns are empty.
std::string csv_row(const StepRecord& r, bool last) {
  CsvLine c;
  c.number(r.t);
  for (int i = 0; i < 2; ++i) c.number(r.pose[i].p.x()).number(r.pose[i].p.y()).number(r.pose[i].psi);
  c.number(r.distance);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 3; ++j) c.number(r.rel_true[i](j));
    for (int j = 0; j < 3; ++j) c.number(r.rel_hat[i](j));
  }
  for (int i = 0; i < 2; ++i) c.number(r.pos_error[i]);
  for (int i = 0; i < 2; ++i) c.number(r.nees[i]);
  for (int i = 0; i < 2; ++i) c.number(r.trace_Ppp[i]);
  for (int j = 0; j < r.num_ranges; ++j) c.number(r.ranges1[static_cast<std::size_t>(j)]);
  if (last) {
    c.empty(14);
  } else {
    for (int i = 0; i < 2; ++i) c.number(r.v_ref[i].x()).number(r.v_ref[i].y()).number(r.v[i].x()).number(r.v[i].y());
    c.number(r.constraint_value[0]).number(r.constraint_value[1]);
    c.integer(r.active[0]).integer(r.active[1]).integer(r.infeasible[0]).integer(r.infeasible[1]);
  }
  c.integer(r.wrong_basin[0]).integer(r.wrong_basin[1]).number(r.truth_basin_weight[0]).number(r.truth_basin_weight[1]);
  if (last) {
    c.empty(6);
  } else {
    c.integer(r.hypotheses[0]).integer(r.hypotheses[1]);
    c.number(r.true_constraint_value[0]).number(r.true_constraint_value[1]).number(r.c1_value[0]).number(r.c1_value[1]);
  }
  return c.take();
}

/// runs.csv: one row per run, every field of a summary.json run entry (docs/simulate.md).
std::string runs_table_header() {
  std::string h =
      "run,seed,min_distance,collision_steps,infeasible_steps,reached_goal,max_position_error,wrong_basin_steps,"
      "steps,min_distance_time,active_steps,final_goal_error_1,final_goal_error_2";
  for (int i = 1; i <= 2; ++i)
    h += fmt::format(
        ",position_error_mean_{0},position_error_rms_{0},position_error_max_{0},position_error_p95_{0},"
        "heading_error_rms_{0},nees_mean_{0},near_position_error_max_{0},near_position_error_p95_{0}",
        i);
  h += ",wrong_basin_steps_1,wrong_basin_steps_2,wrong_basin_near_steps_1,wrong_basin_near_steps_2,"
       "first_wrong_basin_time,unresolved_steps,twin_switches,checked_steps,true_violation_steps,c1_violation_steps,"
       "robots,collision_pairs,robots_at_goal,deadlocked_robots,over_capacity_steps,moments_below_set_steps\n";
  return h;
}

std::string runs_table_row(int k, const RunSummary& s) {
  // The per-robot columns are those of robots 1 and 2 (every robot is in summary.json).
  double max_error = 0.0;
  int wrong = 0;
  for (const EstimationStats& e : s.estimation) max_error = std::max(max_error, e.max);
  for (const int w : s.wrong_basin_steps) wrong += w;
  std::string row = fmt::format("{},{},{:.9g},{},{},{},{:.9g},{},{},{:.9g},{},{:.9g},{:.9g}", k, s.seed, s.min_distance,
                                s.collision_steps, s.infeasible_steps, int(s.reached_goal), max_error, wrong, s.steps,
                                s.min_distance_time, s.active_steps, s.final_goal_error[0], s.final_goal_error[1]);
  for (std::size_t i = 0; i < 2; ++i) {
    const EstimationStats& e = s.estimation[i];
    row += fmt::format(",{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}", e.mean, e.rms, e.max, e.p95,
                       e.heading_rms, e.nees_mean, e.near_max, e.near_p95);
  }
  row +=
      fmt::format(",{},{},{},{},{:.9g},{},{},{},{},{}", s.wrong_basin_steps[0], s.wrong_basin_steps[1],
                  s.wrong_basin_near_steps[0], s.wrong_basin_near_steps[1], s.first_wrong_basin_time,
                  s.unresolved_steps, s.twin_switches, s.checked_steps, s.true_violation_steps, s.c1_violation_steps);
  row += fmt::format(",{},{},{},{},{},{}\n", s.robots, s.collision_pairs, s.robots_at_goal, s.deadlocked_robots,
                     s.over_capacity_steps, s.moments_below_set_steps);
  return row;
}

/// runs/run_NNN_robots.csv: one row per robot per step (robots numbered from 1, docs/simulate.md).
std::string robots_csv_header() {
  return "t,robot,x,y,psi,vref_x,vref_y,v_x,v_y,forward,omega,neighbours,enforced,active,infeasible,constraint,"
         "nearest,max_position_error,goal_error,stalled\n";
}

std::string robots_csv_row(double t, int i, const RobotStep& r, bool last) {
  CsvLine c;
  c.number(t).integer(i + 1).number(r.pose.p.x()).number(r.pose.p.y()).number(r.pose.psi);
  if (last) {
    c.empty(11);
  } else {
    c.number(r.v_ref.x()).number(r.v_ref.y()).number(r.v.x()).number(r.v.y()).number(r.forward).number(r.omega);
    c.integer(r.neighbours).integer(r.enforced).integer(r.active).integer(r.infeasible).number(r.constraint_value);
  }
  c.finite_or_empty(r.nearest).number(r.max_pos_error).number(r.goal_error);
  if (last) c.empty();
  else c.integer(r.stalled);
  return c.take();
}

/// The bin width of the pairs' minimum distances (pair_min_distance_hist.csv, .png).
constexpr double kPairBin = 0.1;  // m

/// Counts of `distances` ≥ 0 in the bins [k·kPairBin, (k + 1)·kPairBin), k = 0, 1, … up to the largest's.
std::vector<long long> pair_min_bins(const std::vector<double>& distances) {
  std::vector<long long> bins;
  for (const double d : distances) {
    const auto k = static_cast<std::size_t>(std::max(0.0, std::floor(d / kPairBin)));
    if (k >= bins.size()) bins.resize(k + 1, 0);
    ++bins[k];
  }
  return bins;
}

/// runs/run_NNN_pairs.csv: every pair's minimum distance over the run.
void write_pairs_csv(const fs::path& path, const RunSummary& s) {
  StreamedFile f(path);
  f.write("robot_i,robot_j,min_distance\n");
  for (int i = 0, p = 0; i < s.robots; ++i)
    for (int j = i + 1; j < s.robots; ++j, ++p)
      f.write(CsvLine().integer(i + 1).integer(j + 1).number(s.pair_min_distance[static_cast<std::size_t>(p)]).take());
  f.close();
}

/// Run 0's paths for the swarm figure, robot by robot: every `stride`-th step and the last, at most
/// 2 · kPathPoints + 1 a robot (the stride doubles when they fill), so that the figure reads one short file
/// once instead of the long file once per robot, and the memory does not grow with the run.
class SwarmPaths {
 public:
  static constexpr int kPathPoints = 500;
  explicit SwarmPaths(std::size_t robots) : paths_(robots) {}
  void add(const SwarmStep& st, bool final) {
    if (step_++ % stride_ != 0 && !final) return;
    for (std::size_t i = 0; i < paths_.size(); ++i) paths_[i].push_back({st.t, st.robots[i].pose});
    if (points() < 2 * kPathPoints || final) return;
    for (auto& path : paths_) {  // keep the steps at multiples of the doubled stride: the even points
      for (std::size_t k = 0; 2 * k < path.size(); ++k) path[k] = path[2 * k];
      path.resize((path.size() + 1) / 2);
    }
    stride_ *= 2;
  }
  /// runs/run_000_paths.csv: `robot, t, x, y, psi`, the robots in order, a blank line after each (a gnuplot
  /// data block per robot; CSV readers skip blank lines).
  void write(const fs::path& path) const {
    StreamedFile f(path);
    f.write("robot,t,x,y,psi\n");
    for (std::size_t i = 0; i < paths_.size(); ++i) {
      for (const auto& [t, pose] : paths_[i])
        f.write(CsvLine()
                    .integer(static_cast<int>(i) + 1)
                    .number(t)
                    .number(pose.p.x())
                    .number(pose.p.y())
                    .number(pose.psi)
                    .take());
      f.write("\n");
    }
    f.close();
  }
  /// Points a robot, for the headings' arrows.
  int points() const { return paths_.empty() ? 0 : static_cast<int>(paths_.front().size()); }

 private:
  std::vector<std::vector<std::pair<double, Pose2>>> paths_;
  long long step_ = 0;
  long long stride_ = 1;
};

/// The files of one run with a time series, written as its steps arrive: runs/run_NNN.csv, the UWB
/// log (optional), and the figure facts of run 0 (of a swarm: its paths). Keeps the steps only when
/// `extra` needs them.
class RunFiles final : public StepSink {
 public:
  RunFiles(const fs::path& vdir, const Scenario& sc, int k, const VariantOutputOptions& opt,
           const std::string& params_ref, RunFigureFacts* facts, nlohmann::json* extra_out)
      : sc_(sc), k_(k), opt_(opt), params_ref_(params_ref), facts_(facts), extra_out_(extra_out),
        robots_csv_(vdir / "runs" / fmt::format("run_{:03d}_robots.csv", k)),
        swarm_csv_(vdir / "runs" / fmt::format("run_{:03d}_swarm.csv", k)), vdir_(vdir) {
    if (robot_count(sc) == 2) {
      csv_.emplace(vdir / "runs" / fmt::format("run_{:03d}.csv", k));
      csv_->write(csv_header(sc));
    }
    robots_csv_.write(robots_csv_header());
    swarm_csv_.write("t,min_distance,closest_i,closest_j,colliding_pairs\n");
    if (opt.logs) log_.emplace(vdir / "logs" / fmt::format("run_{:03d}.uwb.csv", k));
    if (facts_ && robot_count(sc) > 2) paths_.emplace(static_cast<std::size_t>(robot_count(sc)));
  }
  void swarm_step(const SwarmStep& st, bool final) override {
    swarm_csv_.write(CsvLine()
                         .number(st.t)
                         .number(st.min_distance)
                         .integer(st.closest_pair[0] + 1)
                         .integer(st.closest_pair[1] + 1)
                         .integer(st.colliding_pairs)
                         .take());
    for (std::size_t i = 0; i < st.robots.size(); ++i)
      robots_csv_.write(robots_csv_row(st.t, static_cast<int>(i), st.robots[i], final));
    if (paths_) {
      facts_->swarm = true;
      for (const RobotStep& r : st.robots) facts_->bounds.extend(r.pose.p);
      paths_->add(st, final);
    }
    if (!final) return;
    robots_csv_.close();
    swarm_csv_.close();
    if (paths_) {
      paths_->write(vdir_ / "runs" / "run_000_paths.csv");
      facts_->swarm_path_points = paths_->points();
      paths_.reset();
    }
    if (robot_count(sc_) > 2) finish_run();
  }
  void begin(const std::array<RelState, 2>& x0) override {
    if (log_) log_->write(uwb_log_run_header(sc_, x0[0], params_ref_));
  }
  void step(const StepRecord& rec, bool final) override {
    csv_->write(csv_row(rec, final));
    if (log_) log_->write(uwb_log_step_row(rec, final));
    if (opt_.extra) steps_.push_back(rec);
    if (facts_) {
      facts_->present = true;
      ++facts_->rows;
      for (const auto& p : rec.pose) facts_->bounds.extend(p.p);
      if (rec.distance < closest_) {  // the first closest approach, as RunSummary::min_distance_time
        closest_ = rec.distance;
        facts_->closest = {rec.pose[0].p, rec.pose[1].p};
      }
      facts_->max_error1 = std::max(facts_->max_error1, rec.pos_error[0]);
      facts_->wrong_basin_steps += int(rec.wrong_basin[0]) + int(rec.wrong_basin[1]);
    }
    if (!final) return;
    csv_->close();
    finish_run();
  }

 private:
  void finish_run() {
    if (log_) log_->close();
    if (opt_.extra) *extra_out_ = opt_.extra(k_, steps_, facts_);
  }

 public:
 private:
  const Scenario& sc_;
  int k_;
  const VariantOutputOptions& opt_;
  const std::string& params_ref_;
  RunFigureFacts* facts_;
  nlohmann::json* extra_out_;
  std::optional<StreamedFile> csv_;  ///< the two-robot file (two robots only)
  StreamedFile robots_csv_, swarm_csv_;
  fs::path vdir_;
  std::optional<SwarmPaths> paths_;  ///< run 0 of a swarm
  std::optional<StreamedFile> log_;
  std::vector<StepRecord> steps_;
  double closest_ = std::numeric_limits<double>::infinity();
};

}  // namespace

std::string plot_stride(long long rows) {
  constexpr long long kMaxPoints = 20000;
  if (rows <= kMaxPoints) return "";
  return fmt::format("every {} ", (rows + kMaxPoints - 1) / kMaxPoints);
}

void run_variant(const fs::path& dir, VariantResult& v, CampaignOptions co, const VariantOutputOptions& opt) {
  const fs::path vdir = dir / v.dir_name;
  fs::create_directories(vdir / "runs");
  std::string params_ref;
  if (opt.logs) {
    fs::create_directories(vdir / "logs");
    // The parameter set, relative to the logs once the output is in place (dir is a staging sibling);
    // none when the set was changed by overrides (then replay needs --params).
    const fs::path params = fs::absolute(v.scenario.params.source);
    const fs::path logs_final = fs::absolute(opt.final_dir.empty() ? dir : opt.final_dir) / v.dir_name / "logs";
    if (fs::exists(params)) {  // relative to the logs, or absolute when that is shorter
      const std::string rel = fs::relative(params, logs_final).string(), abs = params.lexically_normal().string();
      params_ref = rel.size() <= abs.size() ? rel : abs;
    }
  }
  v.series = std::clamp(opt.series, 0, co.runs);
  v.run_json.clear();
  v.run0 = {};
  std::vector<nlohmann::json> extras(static_cast<std::size_t>(v.series));
  StreamedFile table(vdir / "runs.csv");
  table.write(runs_table_header());
  co.step_sink = [&](int k) -> std::unique_ptr<StepSink> {
    if (k >= v.series) return nullptr;
    return std::make_unique<RunFiles>(vdir, v.scenario, k, opt, params_ref, k == 0 ? &v.run0 : nullptr,
                                      &extras[static_cast<std::size_t>(k)]);
  };
  co.on_run = [&](int k, const RunResult& r) {
    table.write(runs_table_row(k, r.summary));
    if (k >= v.series) return;
    write_pairs_csv(vdir / "runs" / fmt::format("run_{:03d}_pairs.csv", k), r.summary);
    if (k == 0 && r.summary.robots > 2) v.run0.pair_min_bins = pair_min_bins(r.summary.pair_min_distance);
    nlohmann::json j = run_summary_json(r.summary, k);
    if (opt.extra) j[opt.extra_key] = std::move(extras[static_cast<std::size_t>(k)]);
    v.run_json.push_back(std::move(j));
  };
  v.campaign = run_campaign(v.scenario, co);
  table.close();
}

std::vector<std::string> write_figures(const fs::path& dir, const std::vector<VariantResult>& variants) {
  std::vector<std::string> made;
  if (variants.empty()) return made;
  const Scenario& sc0 = variants.front().scenario;
  const double two_R = 2.0 * sc0.params.R;
  const int nv = static_cast<int>(variants.size());
  const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  auto color = [&](int i) { return std::string(colors[i % 6]); };
  auto run0 = [&](const VariantResult& v) { return gp_quote(fig_path(v.dir_name, "runs/run_000.csv")); };
  // A histogram of the distances in column 3 of each variant's `file`, bins of `binw`, 2R dashed.
  auto distance_histogram = [&](const char* name, const char* xlabel, const char* ylabel, const std::string& title,
                                double binw, const std::string& file) {
    std::ostringstream g;
    g << fmt::format("set xlabel '{}'\nset ylabel '{}'\nset style fill transparent solid 0.5\n", xlabel, ylabel);
    g << fmt::format("set title {} noenhanced\n", gp_quote(sc0.name + title));
    g << fmt::format("binw = {:g}\nbin(x) = binw*floor(x/binw) + binw/2\nset boxwidth binw\nset yrange [0:*]\n", binw);
    g << fmt::format("set arrow from {0:g}, graph 0 to {0:g}, graph 1 nohead dt 2 lw 2 lc rgb 'black'\n", two_R);
    g << "plot ";
    for (int i = 0; i < nv; ++i) {
      const VariantResult& v = variants[static_cast<std::size_t>(i)];
      g << (i ? ", " : "")
        << fmt::format("{} skip 1 using (bin($3)):(1.0) smooth frequency with boxes lc rgb '{}' title {} noenhanced",
                       gp_quote(fig_path(v.dir_name, file)), color(i), gp_quote(v.dir_name));
    }
    g << "\n";
    if (render_gnuplot(dir, name, g.str(), 900, 600)) made.push_back(std::string(name) + ".png");
  };

  // The figures of the time series need run 0's CSV (none with --series 0); long runs are plotted
  // with a stride (plot_stride).
  const bool series = variants.front().run0.present;

  // Trajectories (run 0 of each variant), one panel per variant, as Fig. 4.2 / 4.5 / 5.2; the discs of
  // radius R are drawn where the robots came closest.
  if (series) {
    std::ostringstream g;
    const int x1 = column_index(sc0, "x1"), y1 = column_index(sc0, "y1");
    const int x2 = column_index(sc0, "x2"), y2 = column_index(sc0, "y2");
    Eigen::AlignedBox2d bounds;
    for (const auto& v : variants) bounds.extend(v.run0.bounds);
    const double half = 0.5 * bounds.sizes().maxCoeff() + sc0.params.R + 0.3;
    const Vec2 c = bounds.center();
    g << "set size ratio -1\nset xlabel 'x [m]'\nset ylabel 'y [m]'\nset key outside bottom center horizontal\n";
    g << fmt::format("set xrange [{:g}:{:g}]\nset yrange [{:g}:{:g}]\n", c.x() - half, c.x() + half, c.y() - half,
                     c.y() + half);
    g << fmt::format("set multiplot layout 1,{} title {} noenhanced\n", nv,
                     gp_quote(sc0.name + ": trajectories (run 0); discs of radius R at the closest approach; "
                                         "x: the robot's estimate is in the wrong (mirror) basin"));
    const int w1 = column_index(sc0, "wrong1"), w2 = column_index(sc0, "wrong2");
    for (const auto& v : variants) {
      const RunFigureFacts& f = v.run0;
      g << fmt::format("set title {} noenhanced\nunset object\n", gp_quote(v.dir_name));
      g << fmt::format("set object 1 circle at {:g},{:g} size {:g} fs transparent solid 0.25 fc rgb '#1f77b4'\n",
                       f.closest[0].x(), f.closest[0].y(), sc0.params.R);
      g << fmt::format("set object 2 circle at {:g},{:g} size {:g} fs transparent solid 0.25 fc rgb '#d62728'\n",
                       f.closest[1].x(), f.closest[1].y(), sc0.params.R);
      g << fmt::format(
          "plot {0} skip 1 {8}using {1}:{2} with lines lw 2 lc rgb '#1f77b4' title 'robot 1', "
          "'' skip 1 {8}using {3}:{4} with lines lw 2 lc rgb '#d62728' title 'robot 2', "
          "'' skip 1 every ::0::0 using {1}:{2} with points pt 7 ps 1.5 lc rgb '#1f77b4' title 'start', "
          "'' skip 1 every ::0::0 using {3}:{4} with points pt 7 ps 1.5 lc rgb '#d62728' notitle, "
          "'' skip 1 using {1}:(${5} > 0 ? ${2} : 1/0) with points pt 2 ps 0.8 lc rgb '#000000' title "
          "'wrong basin ({7} steps)', "
          "'' skip 1 using {3}:(${6} > 0 ? ${4} : 1/0) with points pt 2 ps 0.8 lc rgb '#000000' notitle\n",
          run0(v), x1, y1, x2, y2, w1, w2, f.wrong_basin_steps, plot_stride(f.rows));
    }
    g << "unset multiplot\n";
    if (render_gnuplot(dir, "trajectories", g.str(), 520 * nv + 80, 640)) made.push_back("trajectories.png");
  }

  // True centre distance against time, every run with a time series, with the 2R line (Fig. 4.1 /
  // 4.3 / 5.1 / 5.3).
  if (series) {
    std::ostringstream g;
    const int t = column_index(sc0, "t"), d = column_index(sc0, "distance");
    g << "set xlabel 't [s]'\nset ylabel '|p_{12}| [m]'\nset key top right\n";
    const int shown = variants.front().series;
    g << fmt::format("set title {} noenhanced\n",
                     gp_quote(sc0.name + (shown == variants.front().campaign.totals.runs
                                              ? std::string(": true distance (all runs; 2R dashed)")
                                              : fmt::format(": true distance (runs 0 to {}; 2R dashed)", shown - 1))));
    g << fmt::format("set yrange [0:*]\nplot {:g} with lines dt 2 lw 2 lc rgb 'black' title '2R = {:g} m'", two_R,
                     two_R);
    for (int i = 0; i < nv; ++i) {
      const VariantResult& v = variants[static_cast<std::size_t>(i)];
      g << fmt::format(
          ", for [k=0:{}] sprintf({}, k) skip 1 {}using {}:{} with lines lw 1 lc rgb '{}' title "
          "(k==0 ? {} : '') noenhanced",
          v.series - 1, gp_quote(v.dir_name + "/runs/run_%03d.csv"), plot_stride(v.run0.rows), t, d, color(i),
          gp_quote(v.dir_name));
    }
    g << "\n";
    if (render_gnuplot(dir, "distance", g.str(), 1000, 600)) made.push_back("distance.png");
  }

  // Estimation error of robot 1 (run 0) with its 3-sigma envelope from the EKF covariance.
  if (series) {
    std::ostringstream g;
    const int t = column_index(sc0, "t"), e = column_index(sc0, "err1"), tr = column_index(sc0, "trP1");
    double emax = 0.0;
    for (const auto& v : variants) emax = std::max(emax, v.run0.max_error1);
    // The 3σ envelope can grow far beyond the error (e.g. the DEKF with β > 0): clip the axis to the error.
    g << fmt::format("set yrange [0:{:g}]\n", std::max(2.0 * emax, 0.05));
    g << "set xlabel 't [s]'\nset ylabel '|e_{12}| [m]'\nset key top right\n";
    g << fmt::format("set title {} noenhanced\n",
                     gp_quote(sc0.name + ": robot 1 position error (run 0) and 3 sqrt(tr P_pp)"));
    g << "plot ";
    for (int i = 0; i < nv; ++i) {
      const VariantResult& v = variants[static_cast<std::size_t>(i)];
      g << (i ? ", " : "")
        << fmt::format(
               "{0} skip 1 {7}using {1}:{2} with lines lw 2 lc rgb '{3}' title {4} noenhanced, "
               "'' skip 1 {7}using {1}:(3*sqrt(${5})) with lines dt 3 lc rgb '{3}' title {6} noenhanced",
               run0(v), t, e, color(i), gp_quote(v.dir_name + " |e|"), tr, gp_quote(v.dir_name + " 3σ"),
               plot_stride(v.run0.rows));
    }
    g << "\n";
    if (render_gnuplot(dir, "estimation_error", g.str(), 1000, 600)) made.push_back("estimation_error.png");
  }

  // Swarms (more than two robots): trajectories of every robot, the minimum pairwise distance over time,
  // the per-pair minimum distances (run 0 of each variant; the long files of docs/simulate.md).
  if (variants.front().run0.swarm) {
    const int n = robot_count(sc0);
    bool unicycles = false;
    for (const RobotModel& m : sc0.swarm.model) unicycles = unicycles || m.kind == RobotModelKind::unicycle;
    std::ostringstream g;
    Eigen::AlignedBox2d bounds;
    for (const auto& v : variants) bounds.extend(v.run0.bounds);
    const double half = 0.5 * bounds.sizes().maxCoeff() + sc0.params.R + 0.3;
    const Vec2 c = bounds.center();
    g << "$goals << EOD\n";
    for (int i = 0; i < n; ++i)
      g << fmt::format("{:g} {:g} {}\n", sc0.tasks[static_cast<std::size_t>(i)].goal.p.x(),
                       sc0.tasks[static_cast<std::size_t>(i)].goal.p.y(), i + 1);
    g << "EOD\nset size ratio -1\nset xlabel 'x [m]'\nset ylabel 'y [m]'\nunset key\n";
    g << fmt::format("set xrange [{:g}:{:g}]\nset yrange [{:g}:{:g}]\n", c.x() - half, c.x() + half, c.y() - half,
                     c.y() + half);
    g << fmt::format("set multiplot layout 1,{} title {} noenhanced\n", nv,
                     gp_quote(fmt::format("{}: trajectories of the {} robots (run 0); dots: starts, circles: goals{}",
                                          sc0.name, n, unicycles ? ", arrows: headings" : "")));
    // One data block per robot in the paths file (SwarmPaths), coloured by its robot number as the goals.
    for (const auto& v : variants) {
      const std::string f = gp_quote(fig_path(v.dir_name, "runs/run_000_paths.csv"));
      g << fmt::format("set title {} noenhanced\n", gp_quote(v.dir_name));
      g << fmt::format(
          "plot {0} skip 1 using 3:4:1 with lines lw 1.5 lc variable, "
          "'' skip 1 every ::0::0 using 3:4:1 with points pt 7 ps 0.8 lc variable, "
          "$goals using 1:2:3 with points pt 6 ps 1.2 lc variable",
          f);
      if (unicycles)
        g << fmt::format(
            ", {} skip 1 every {} using 3:4:(0.3*cos($5)):(0.3*sin($5)):1 with vectors head size 0.08,20 lc variable",
            f, std::max(1, v.run0.swarm_path_points / 12));
      g << "\n";
    }
    g << "unset multiplot\n";
    if (render_gnuplot(dir, "swarm_trajectories", g.str(), std::max(1000, 640 * nv + 80), 700))
      made.push_back("swarm_trajectories.png");

    std::ostringstream d;
    d << "set xlabel 't [s]'\nset ylabel 'min_{i<j} |p_i - p_j| [m]'\nset key top right\nset yrange [0:*]\n";
    d << fmt::format("set title {} noenhanced\n",
                     gp_quote(sc0.name + ": minimum pairwise distance (run 0; collision distance 2R dashed)"));
    d << fmt::format("plot {:g} with lines dt 2 lw 2 lc rgb 'black' title '2R = {:g} m'", two_R, two_R);
    for (int i = 0; i < nv; ++i) {
      const VariantResult& v = variants[static_cast<std::size_t>(i)];
      d << fmt::format(", {} skip 1 using 1:2 with lines lw 1.5 lc rgb '{}' title {} noenhanced",
                       gp_quote(fig_path(v.dir_name, "runs/run_000_swarm.csv")), color(i), gp_quote(v.dir_name));
    }
    d << "\n";
    if (render_gnuplot(dir, "min_pairwise_distance", d.str(), 1000, 600)) made.push_back("min_pairwise_distance.png");

    // The pairs' histogram from its bins (N(N − 1)/2 pairs: gnuplot's own binning of the pairs file took 4 s
    // at N = 1000), one column per variant.
    {
      std::size_t first = std::numeric_limits<std::size_t>::max(), bins = 0;  // from the first non-empty bin
      for (const auto& v : variants) {
        bins = std::max(bins, v.run0.pair_min_bins.size());
        const auto& b = v.run0.pair_min_bins;
        const auto nonzero = std::find_if(b.begin(), b.end(), [](long long count) { return count > 0; });
        first = std::min(first, static_cast<std::size_t>(nonzero - b.begin()));
      }
      StreamedFile csv(dir / "pair_min_distance_hist.csv");
      csv.write("bin_lo,bin_hi");
      for (const auto& v : variants) csv.write("," + v.dir_name);
      csv.write("\n");
      for (std::size_t k = first; k < bins; ++k) {
        CsvLine row;
        row.number(static_cast<double>(k) * kPairBin).number(static_cast<double>(k + 1) * kPairBin);
        for (const auto& v : variants) row.integer(k < v.run0.pair_min_bins.size() ? v.run0.pair_min_bins[k] : 0);
        csv.write(row.take());
      }
      csv.close();
      std::ostringstream h;
      h << "set xlabel 'min_t |p_i - p_j| [m]'\nset ylabel 'pairs'\nset style fill transparent solid 0.5\n";
      h << fmt::format("set title {} noenhanced\n",
                       gp_quote(sc0.name + ": minimum distance of every pair (run 0; 2R dashed)"));
      h << fmt::format("set boxwidth {:g}\nset yrange [0:*]\n", kPairBin);
      h << fmt::format("set arrow from {0:g}, graph 0 to {0:g}, graph 1 nohead dt 2 lw 2 lc rgb 'black'\n", two_R);
      h << "plot ";
      for (int i = 0; i < nv; ++i)
        h << (i ? ", " : "")
          << fmt::format(
                 "'pair_min_distance_hist.csv' skip 1 using (($1 + $2) / 2):{} with boxes lc rgb '{}' title {} "
                 "noenhanced",
                 i + 3, color(i), gp_quote(variants[static_cast<std::size_t>(i)].dir_name));
      h << "\n";
      if (render_gnuplot(dir, "pair_min_distance_hist", h.str(), 900, 600))
        made.push_back("pair_min_distance_hist.png");
    }
  }

  // Monte Carlo histogram of per-run minimum distance.
  if (variants.front().campaign.totals.runs > 1)
    distance_histogram("min_distance_hist", "min_t |p_{12}| [m]", "runs", ": minimum true distance per run (2R dashed)",
                       0.02, "runs.csv");
  return made;
}

}  // namespace relsafe::cli
