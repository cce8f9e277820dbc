// relsafe::sim from Python: parameter sets and scenarios (the library's loaders and validation), Monte Carlo
// campaigns (the summary.json document as a dict, the time series of the runs asked for as numpy arrays).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "relsafe/core/safety_filter.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/params.hpp"
#include "relsafe/sim/replay.hpp"
#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/simulator.hpp"
#include "relsafe/sim/summary_json.hpp"
#include "relsafe/sim/uwb_log.hpp"
#include "relsafe/version.hpp"

namespace relsafe::python {
namespace {

Eigen::Matrix2d box_matrix(const VelocityBox& b) {
  Eigen::Matrix2d m;
  m << b.lo(0), b.hi(0), b.lo(1), b.hi(1);
  return m;
}

/// One run's time series, step by step as the simulator produces it (StepRecord), flattened per field.
struct SeriesBuffer {
  std::vector<double> t, distance, pose, rel_true, rel_hat, pos_error, nees, trace_Ppp, v_ref, v, omega,
      constraint_value;
  std::vector<std::uint8_t> active, infeasible, wrong_basin;

  void add(const StepRecord& r) {
    t.push_back(r.t);
    distance.push_back(r.distance);
    for (int i = 0; i < 2; ++i) {
      const auto k = static_cast<std::size_t>(i);
      pose.insert(pose.end(), {r.pose[k].p(0), r.pose[k].p(1), r.pose[k].psi});
      rel_true.insert(rel_true.end(), r.rel_true[k].data(), r.rel_true[k].data() + 3);
      rel_hat.insert(rel_hat.end(), r.rel_hat[k].data(), r.rel_hat[k].data() + 3);
      pos_error.push_back(r.pos_error[k]);
      nees.push_back(r.nees[k]);
      trace_Ppp.push_back(r.trace_Ppp[k]);
      v_ref.insert(v_ref.end(), {r.v_ref[k](0), r.v_ref[k](1)});
      v.insert(v.end(), {r.v[k](0), r.v[k](1)});
      omega.push_back(r.omega[k]);
      constraint_value.push_back(r.constraint_value[k]);
      active.push_back(r.active[k]);
      infeasible.push_back(r.infeasible[k]);
      wrong_basin.push_back(r.wrong_basin[k]);
    }
  }

  template <class T>
  static py::array_t<T> array(const std::vector<T>& data, std::vector<py::ssize_t> shape) {
    return py::array_t<T>(shape, data.data());
  }
  template <class T>
  static py::array_t<bool> flags(const std::vector<T>& data, const std::vector<py::ssize_t>& shape) {
    py::array_t<bool> a(shape);
    bool* out = a.mutable_data();
    for (std::size_t k = 0; k < data.size(); ++k) out[k] = data[k] != 0;
    return a;
  }

  py::dict to_python() const {
    const auto n = static_cast<py::ssize_t>(t.size());
    py::dict d;
    d["t"] = array(t, {n});
    d["distance"] = array(distance, {n});
    d["pose"] = array(pose, {n, 2, 3});
    d["rel_true"] = array(rel_true, {n, 2, 3});
    d["rel_hat"] = array(rel_hat, {n, 2, 3});
    d["pos_error"] = array(pos_error, {n, 2});
    d["nees"] = array(nees, {n, 2});
    d["trace_Ppp"] = array(trace_Ppp, {n, 2});
    d["v_ref"] = array(v_ref, {n, 2, 2});
    d["v"] = array(v, {n, 2, 2});
    d["omega"] = array(omega, {n, 2});
    d["constraint_value"] = array(constraint_value, {n, 2});
    d["active"] = flags(active, {n, 2});
    d["infeasible"] = flags(infeasible, {n, 2});
    d["wrong_basin"] = flags(wrong_basin, {n, 2});
    return d;
  }
};

/// One run's time series of every robot (SwarmStep, the rows of run_NNN_robots.csv and run_NNN_swarm.csv), for any
/// number of robots: arrays (steps, N, ...). The final step has no input: its v_ref, v, forward, omega and
/// constraint_value are NaN, its neighbours and enforced −1, its active, infeasible and stalled false (the CSV's
/// empty fields).
struct SwarmSeriesBuffer {
  int robots = 0;
  std::vector<double> t, min_distance, pose, v_ref, v, forward, omega, constraint_value, nearest, max_pos_error,
      goal_error;
  std::vector<std::int32_t> closest_pair, colliding_pairs, neighbours, enforced;
  std::vector<std::uint8_t> active, infeasible, stalled;

  void add(const SwarmStep& st, bool final) {
    robots = static_cast<int>(st.robots.size());
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    t.push_back(st.t);
    min_distance.push_back(st.min_distance);
    closest_pair.insert(closest_pair.end(), {st.closest_pair[0], st.closest_pair[1]});
    colliding_pairs.push_back(st.colliding_pairs);
    for (const RobotStep& r : st.robots) {
      pose.insert(pose.end(), {r.pose.p(0), r.pose.p(1), r.pose.psi});
      v_ref.insert(v_ref.end(), {final ? nan : r.v_ref(0), final ? nan : r.v_ref(1)});
      v.insert(v.end(), {final ? nan : r.v(0), final ? nan : r.v(1)});
      forward.push_back(final ? nan : r.forward);
      omega.push_back(final ? nan : r.omega);
      constraint_value.push_back(final ? nan : r.constraint_value);
      neighbours.push_back(final ? -1 : r.neighbours);
      enforced.push_back(final ? -1 : r.enforced);
      active.push_back(!final && r.active);
      infeasible.push_back(!final && r.infeasible);
      stalled.push_back(!final && r.stalled);
      nearest.push_back(r.nearest);
      max_pos_error.push_back(r.max_pos_error);
      goal_error.push_back(r.goal_error);
    }
  }

  py::dict to_python() const {
    const auto n = static_cast<py::ssize_t>(t.size());
    const auto N = static_cast<py::ssize_t>(robots);
    py::dict d;
    d["t"] = SeriesBuffer::array(t, {n});
    d["min_distance"] = SeriesBuffer::array(min_distance, {n});
    d["closest_pair"] = SeriesBuffer::array(closest_pair, {n, 2});
    d["colliding_pairs"] = SeriesBuffer::array(colliding_pairs, {n});
    d["pose"] = SeriesBuffer::array(pose, {n, N, 3});
    d["v_ref"] = SeriesBuffer::array(v_ref, {n, N, 2});
    d["v"] = SeriesBuffer::array(v, {n, N, 2});
    d["forward"] = SeriesBuffer::array(forward, {n, N});
    d["omega"] = SeriesBuffer::array(omega, {n, N});
    d["constraint_value"] = SeriesBuffer::array(constraint_value, {n, N});
    d["neighbours"] = SeriesBuffer::array(neighbours, {n, N});
    d["enforced"] = SeriesBuffer::array(enforced, {n, N});
    d["active"] = SeriesBuffer::flags(active, {n, N});
    d["infeasible"] = SeriesBuffer::flags(infeasible, {n, N});
    d["stalled"] = SeriesBuffer::flags(stalled, {n, N});
    d["nearest"] = SeriesBuffer::array(nearest, {n, N});
    d["max_pos_error"] = SeriesBuffer::array(max_pos_error, {n, N});
    d["goal_error"] = SeriesBuffer::array(goal_error, {n, N});
    return d;
  }
};

/// Every run's sink: polls the stop flag at each step (every robot count); records the steps of the runs with
/// a time series, the two-robot record (two robots) and every robot's step.
class PythonStepSink final : public StepSink {
 public:
  PythonStepSink(const StopFlag& stop, SeriesBuffer* series, SwarmSeriesBuffer* swarm)
      : stop_(stop), series_(series), swarm_(swarm) {}
  void step(const StepRecord& rec, bool) override {
    if (series_) series_->add(rec);
  }
  void swarm_step(const SwarmStep& st, bool final) override {  // before step() in each step
    stop_.throw_if_requested();
    if (swarm_) swarm_->add(st, final);
  }

 private:
  const StopFlag& stop_;
  SeriesBuffer* series_;
  SwarmSeriesBuffer* swarm_;
};

std::vector<Scenario> scenarios_argument(const py::object& scenario, const ScenarioLoadOptions& load) {
  if (py::isinstance<py::str>(scenario)) return load_scenario(scenario.cast<std::string>(), load);
  if (!load.overrides.empty() || !load.filter.empty() || !load.only_variant.empty())
    throw InputError("overrides", "", "overrides, filter and variant apply to a scenario file (pass its path)");
  if (py::isinstance<Scenario>(scenario)) return {scenario.cast<Scenario>()};
  return scenario.cast<std::vector<Scenario>>();
}

py::dict simulate(const py::object& scenario, const std::vector<std::string>& overrides, std::optional<int> runs,
                  std::optional<std::uint64_t> seed, int series, int threads, const std::string& filter,
                  const std::string& variant) {
  ScenarioLoadOptions load;
  load.overrides = overrides;
  load.filter = filter;
  load.only_variant = variant;
  if (!filter.empty()) family_argument(filter, "filter");
  if (runs && (*runs < 1 || *runs > 1000000))
    throw InputError("runs", "", "expected an integer from 1 to 1000000, got " + std::to_string(*runs));
  if (series < 0) throw InputError("series", "", "expected a number of runs >= 0, got " + std::to_string(series));
  std::string file = py::isinstance<py::str>(scenario) ? scenario.cast<std::string>() : std::string();
  std::vector<Scenario> scenarios = scenarios_argument(scenario, load);
  for (Scenario& sc : scenarios) {
    if (runs) sc.runs = *runs;
    if (seed) sc.seed = *seed;
  }
  if (file.empty() && !scenarios.empty()) file = scenarios.front().source;

  struct Variant {
    CampaignResult campaign;
    std::vector<nlohmann::json> run_json;
    std::vector<SeriesBuffer> series;
    std::vector<SwarmSeriesBuffer> swarm;
  };
  std::vector<Variant> variants(scenarios.size());
  StopFlag stop;
  run_interruptible(stop, [&] {
    for (std::size_t v = 0; v < scenarios.size(); ++v) {
      const Scenario& sc = scenarios[v];
      Variant& out = variants[v];
      const int kept = std::min(series, sc.runs);
      out.series.resize(static_cast<std::size_t>(kept));
      out.swarm.resize(static_cast<std::size_t>(kept));
      CampaignOptions co;
      co.runs = sc.runs;
      co.seed = sc.seed;
      co.threads = threads;
      co.step_sink = [&](int run) -> std::unique_ptr<StepSink> {
        const bool keep = run < kept;
        return std::make_unique<PythonStepSink>(stop, keep ? &out.series[static_cast<std::size_t>(run)] : nullptr,
                                                keep ? &out.swarm[static_cast<std::size_t>(run)] : nullptr);
      };
      co.on_run = [&](int run, const RunResult& r) {
        if (run < kept) out.run_json.push_back(run_summary_json(r.summary, run));
      };
      out.campaign = run_campaign(sc, co);
    }
  });

  nlohmann::json summary = simulation_summary_json(file, overrides, scenarios.front());
  py::dict series_out, swarm_out;
  for (std::size_t v = 0; v < scenarios.size(); ++v) {
    const std::string name = variant_name(scenarios[v]);
    summary["variants"].push_back(variant_summary_json(name, scenarios[v], variants[v].campaign.totals,
                                                       static_cast<int>(variants[v].series.size()),
                                                       variants[v].run_json));
    py::list runs_out;
    for (const SeriesBuffer& b : variants[v].series) runs_out.append(b.to_python());
    series_out[py::str(name)] = runs_out;
    py::list swarm_runs;
    for (const SwarmSeriesBuffer& b : variants[v].swarm) swarm_runs.append(b.to_python());
    swarm_out[py::str(name)] = swarm_runs;
  }
  py::dict result;
  result["summary"] = to_python(summary);
  result["series"] = series_out;
  result["swarm_series"] = swarm_out;
  return result;
}

/// A replay's rows as arrays; polls the stop flag at each row.
class ReplayCollector final : public ReplayStepSink {
 public:
  explicit ReplayCollector(const StopFlag& stop) : stop_(stop) {}
  void begin(const ReplayReport& report) override {
    families_ = report.families.size();
    unicycle_ = report.unicycle_offset > 0.0;
  }
  void step(const ReplayStep& s) override {
    stop_.throw_if_requested();
    t_.push_back(s.t);
    x_hat_.insert(x_hat_.end(), s.x_hat.data(), s.x_hat.data() + 3);
    P_.insert(P_.end(), s.P.data(), s.P.data() + 9);  // symmetric: the storage order does not matter
    const RelState truth = s.truth ? *s.truth : RelState::Constant(NAN);
    truth_.insert(truth_.end(), truth.data(), truth.data() + 3);
    pos_error_.push_back(s.pos_error);
    nees_.push_back(s.nees);
    for (std::size_t f = 0; f < families_; ++f) {
      const ReplayFamilyStep& fs = s.family[f];
      v_.insert(v_.end(), {fs.v(0), fs.v(1)});
      value_.push_back(fs.constraint_value);
      active_.push_back(fs.active);
      infeasible_.push_back(fs.infeasible);
      violation_.push_back(fs.true_violation);
      if (unicycle_) unicycle_input_.insert(unicycle_input_.end(), {fs.unicycle.v, fs.unicycle.omega});
    }
  }
  py::dict to_python() const {
    const auto n = static_cast<py::ssize_t>(t_.size());
    const auto f = static_cast<py::ssize_t>(families_);
    py::dict d;
    d["t"] = SeriesBuffer::array(t_, {n});
    d["x_hat"] = SeriesBuffer::array(x_hat_, {n, 3});
    d["P"] = SeriesBuffer::array(P_, {n, 3, 3});
    d["truth"] = SeriesBuffer::array(truth_, {n, 3});
    d["pos_error"] = SeriesBuffer::array(pos_error_, {n});
    d["nees"] = SeriesBuffer::array(nees_, {n});
    d["v"] = SeriesBuffer::array(v_, {n, f, 2});
    d["constraint_value"] = SeriesBuffer::array(value_, {n, f});
    d["active"] = SeriesBuffer::flags(active_, {n, f});
    d["infeasible"] = SeriesBuffer::flags(infeasible_, {n, f});
    d["true_violation"] = SeriesBuffer::flags(violation_, {n, f});
    if (unicycle_) d["unicycle"] = SeriesBuffer::array(unicycle_input_, {n, f, 2});  // (v, ω) per family
    return d;
  }

 private:
  const StopFlag& stop_;
  std::size_t families_ = 0;
  bool unicycle_ = false;
  std::vector<double> t_, x_hat_, P_, truth_, pos_error_, nees_, v_, value_, unicycle_input_;
  std::vector<std::uint8_t> active_, infeasible_, violation_;
};

std::optional<double> variance_argument(const std::optional<double>& x, const char* what, bool positive) {
  if (x && !(std::isfinite(*x) && (positive ? *x > 0.0 : *x >= 0.0)))
    throw InputError(what, "", positive ? "expected a finite number > 0" : "expected a finite number >= 0");
  return x;
}

py::dict replay(const std::string& log_path, const std::string& params, const std::optional<double>& Q,
                const std::optional<double>& V, const std::optional<double>& P0, const std::optional<double>& beta,
                double gate_sigma, const py::object& calibrate_bias,
                const std::optional<std::vector<std::string>>& families, double activation_range,
                const std::optional<Eigen::Vector3d>& init, const std::optional<double>& unicycle) {
  ReplayOptions ro;
  if (!(std::isfinite(gate_sigma) && gate_sigma >= 0.0)) throw InputError("gate_sigma", "", "expected a number >= 0");
  ro.gate_sigma = gate_sigma;
  if (!(std::isfinite(activation_range) && activation_range >= 0.0))
    throw InputError("activation_range", "", "expected a range in m");
  ro.activation_range = activation_range;
  if (init) ro.init = *init;
  if (py::isinstance<py::bool_>(calibrate_bias)) {
    ro.calibrate_bias = calibrate_bias.cast<bool>() ? BiasCalibration::constant : BiasCalibration::none;
  } else if (!calibrate_bias.is_none()) {
    const auto window = calibrate_bias.cast<std::array<double, 2>>();
    if (!(window[0] < window[1])) throw InputError("calibrate_bias", "", "expected True or (t0, t1) with t0 < t1");
    ro.calibrate_bias = BiasCalibration::constant;  // a constant bias per pair, as the CLI's --calibrate-bias
    ro.calib_t0 = window[0];
    ro.calib_t1 = window[1];
  }
  if (families) {
    ro.families.clear();
    for (const std::string& name : *families) {
      const Family f = family_argument(name, "families");
      if (f == Family::none || f == Family::centralized)
        throw InputError("families", "", "expected names among cor1, prop1, prop2, thm5, thm6, got '" + name + "'");
      ro.families.push_back(f);
    }
  }
  const ReplayEstimatorChoice choice{variance_argument(Q, "Q", false), variance_argument(V, "V", true),
                                     variance_argument(P0, "P0", true), variance_argument(beta, "beta", false), ""};
  const std::string params_path = replay_parameter_file(log_path, params, "params=");
  const ParameterSet ps = load_parameter_set(params_path);
  UwbLogReader log(log_path, ps);
  set_replay_estimator(ro, log.header(), log.num_ranges(), choice);
  ro.unicycle_offset = replay_unicycle_offset(unicycle, log.header(), "unicycle");  // l < R: checked by replay_log
  StopFlag stop;
  ReplayCollector rows(stop);
  const ReplayReport rep = run_interruptible(stop, [&] { return replay_log(log, ps, ro, &rows); });
  nlohmann::json j = replay_report_json(rep, ro);
  j["tool"] = "relsafe";
  j["version"] = kVersion;
  j["command"] = "replay";
  j["log"] = log_path;
  j["parameter_set"] = {{"name", ps.name}, {"file", params_path}};
  j["estimator"] = replay_estimator_json(ro);
  j["options"] = {{"robots", replay_robots_json(ro, unicycle.has_value())}};
  j["input_for_families"] = log.has_vref() ? "vref (nominal) filtered by each family" : "logged velocity";
  py::list names;
  for (Family f : ro.families) names.append(std::string(family_name(f)));
  py::dict out;
  out["report"] = to_python(j);
  out["steps"] = rows.to_python();
  out["families"] = names;
  return out;
}

}  // namespace

void bind_sim(py::module_& m) {
  py::class_<ParameterSet>(m, "ParameterSet",
                           "A validated parameter set (params.hpp; keys in docs/parameters.md). Load it with "
                           "load_parameter_set.")
      .def_readonly("name", &ParameterSet::name)
      .def_readonly("description", &ParameterSet::description)
      .def_readonly("source", &ParameterSet::source)
      .def_readonly("R", &ParameterSet::R)
      .def_readonly("alpha", &ParameterSet::alpha)
      .def_readonly("w", &ParameterSet::w)
      .def_readonly("gamma", &ParameterSet::gamma)
      .def_readonly("kb", &ParameterSet::kb)
      .def_readonly("eta", &ParameterSet::eta)
      .def_readonly("iss_M", &ParameterSet::iss_M)
      .def_readonly("iss_Mdot", &ParameterSet::iss_Mdot)
      .def_readonly("m1", &ParameterSet::m1)
      .def_readonly("m2", &ParameterSet::m2)
      .def_readonly("gamma_h", &ParameterSet::gamma_h)
      .def_readonly("rho_max", &ParameterSet::rho_max)
      .def_property_readonly(
          "v_box", [](const ParameterSet& ps) { return box_matrix(ps.limits.v); },
          "U_ad as [[vx_lo, vx_hi], [vy_lo, vy_hi]].")
      .def_property_readonly("omega",
                             [](const ParameterSet& ps) {
                               return std::array<double, 2>{ps.limits.omega_lo, ps.limits.omega_hi};
                             })
      .def_property_readonly("tags1", [](const ParameterSet& ps) { return Eigen::MatrixXd(ps.tags1); })
      .def_property_readonly("tags2", [](const ParameterSet& ps) { return Eigen::MatrixXd(ps.tags2); })
      .def("condition_params", &ParameterSet::condition_params, py::arg("robot") = 0,
           "Robot i's (0 or 1) condition constants: its own w_i and gamma_i.")
      .def("layout_for", &ParameterSet::layout_for, py::arg("robot") = 0, "Robot i's view of the tags (own first).")
      .def("__repr__",
           [](const ParameterSet& ps) { return "ParameterSet('" + ps.name + "', source='" + ps.source + "')"; });

  m.def(
      "load_parameter_set",
      [](const std::string& path, const std::vector<std::string>& overrides) {
        return load_parameter_set(path, overrides);
      },
      py::arg("path"), py::arg("overrides") = std::vector<std::string>{},
      "Loads and validates a parameter-set file (overrides: 'dotted.key=yaml-value'). Raises InputError (a "
      "ValueError) naming the file and the key.");
  m.def("parse_parameter_set", &parse_parameter_set, py::arg("yaml_text"), py::arg("source") = "<string>",
        "The same for YAML text; `source` names it in messages.");

  py::class_<Scenario>(m, "Scenario", "One variant of a scenario file (scenario.hpp; keys in docs/parameters.md).")
      .def_readonly("name", &Scenario::name)
      .def_readonly("description", &Scenario::description)
      .def_readonly("source", &Scenario::source)
      .def_readonly("variant", &Scenario::variant)
      .def_readonly("params", &Scenario::params)
      .def_readwrite("runs", &Scenario::runs)
      .def_readwrite("seed", &Scenario::seed)
      .def_readonly("duration", &Scenario::duration)
      .def_property_readonly("Ts", [](const Scenario& sc) { return sc.estimator.Ts; })
      .def_property_readonly("family", [](const Scenario& sc) { return std::string(family_name(sc.filter.family)); })
      .def_property_readonly("estimator",
                             [](const Scenario& sc) { return std::string(estimator_kind_name(sc.estimator.kind)); })
      .def("__repr__", [](const Scenario& sc) { return "Scenario('" + sc.name + "', variant='" + sc.variant + "')"; });

  m.def(
      "load_scenario",
      [](const std::string& path, const std::vector<std::string>& overrides, const std::string& filter,
         const std::string& variant) {
        if (!filter.empty()) family_argument(filter, "filter");
        return load_scenario(path, ScenarioLoadOptions{overrides, filter, variant});
      },
      py::arg("path"), py::arg("overrides") = std::vector<std::string>{}, py::arg("filter") = "",
      py::arg("variant") = "",
      "Loads a scenario file and expands its variants (a list of Scenario). Raises InputError naming the file "
      "and the key.");
  m.def(
      "parse_scenario",
      [](const std::string& yaml_text, const std::string& source, const std::vector<std::string>& overrides,
         const std::string& filter, const std::string& variant) {
        if (!filter.empty()) family_argument(filter, "filter");
        return parse_scenario(yaml_text, source, ScenarioLoadOptions{overrides, filter, variant});
      },
      py::arg("yaml_text"), py::arg("source") = "<string>", py::arg("overrides") = std::vector<std::string>{},
      py::arg("filter") = "", py::arg("variant") = "",
      "The same for scenario text (e.g. a swarm's starts and goals written from Python): `source` names it in "
      "messages and locates `params: FILE` (relative to the directory of `source`).");

  m.def("simulate", &simulate, py::arg("scenario"), py::arg("overrides") = std::vector<std::string>{},
        py::arg("runs") = py::none(), py::arg("seed") = py::none(), py::kw_only(), py::arg("series") = 1,
        py::arg("threads") = 0, py::arg("filter") = "", py::arg("variant") = "",
        "Monte Carlo campaign of every variant (run k uses run_seed(seed, k); the numbers do not depend on "
        "`threads`). Returns {'summary': the summary.json document, 'series': {variant: [one dict of numpy arrays "
        "per run, for the first `series` runs: the two-robot record, empty for more robots]}, 'swarm_series': "
        "{variant: [the same runs, every robot: pose (steps, N, 3), v (steps, N, 2), min_distance (steps,), ...]}}. "
        "Releases the GIL; Ctrl-C raises KeyboardInterrupt.");

  m.def("replay", &replay, py::arg("log"), py::arg("params") = "", py::kw_only(), py::arg("Q") = py::none(),
        py::arg("V") = py::none(), py::arg("P0") = py::none(), py::arg("beta") = py::none(),
        py::arg("gate_sigma") = 0.0, py::arg("calibrate_bias") = false, py::arg("families") = py::none(),
        py::arg("activation_range") = 2.0, py::arg("init") = py::none(), py::arg("unicycle") = py::none(),
        "Robot 1's EKF over a recorded UWB log and every family open loop (docs/replay.md): {'report': the "
        "replay.json document (without its file names), 'steps': arrays per row (t, x_hat, P, truth, pos_error, "
        "nees; v, constraint_value, active, infeasible, true_violation per family; unicycle: (v, omega) per family for "
        "unicycles), 'families': their names}. "
        "Settings not given come from the log's header, else the thesis defaults; params: the log's '# params:' "
        "line when empty; unicycle: the offset l (m) of the point unicycles steer, as the CLI's --unicycle (default: "
        "the log's '# unicycle:' line, else holonomic robots). Releases the GIL; Ctrl-C raises KeyboardInterrupt.");
}

}  // namespace relsafe::python
