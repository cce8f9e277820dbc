// relsafe::verify from Python: the falsifier and counterexamples (the documents `relsafe falsify --json` and
// `relsafe counterexample` write), observability maps of a tag layout (numpy arrays over the grid).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include <cmath>
#include <optional>

#include "bindings.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/verify/claims.hpp"
#include "relsafe/verify/claims_json.hpp"
#include "relsafe/verify/counterexample.hpp"
#include "relsafe/verify/deadline.hpp"
#include "relsafe/verify/falsifier.hpp"
#include "relsafe/verify/observability.hpp"

namespace relsafe::python {
namespace {

template <class T>
py::array_t<T> grid_array(const std::vector<T>& v, const verify::MapGrid& g) {
  return py::array_t<T>(
      {static_cast<py::ssize_t>(g.psi_deg.n), static_cast<py::ssize_t>(g.y.n), static_cast<py::ssize_t>(g.x.n)},
      v.data());
}

py::array_t<double> axis_values(const verify::GridAxis& a) {
  py::array_t<double> out(a.n);
  for (int i = 0; i < a.n; ++i) out.mutable_at(i) = a.at(i);
  return out;
}

verify::ClaimId claim_argument(const std::string& name) {
  const auto id = verify::claim_from_name(name);
  if (!id) throw InputError("claims", "", "expected claim ids from: " + verify::claim_list() + "; got '" + name + "'");
  return *id;
}

}  // namespace

ParameterSet parameter_set_argument(const py::object& params, bool weights_sum_to_one) {
  if (py::isinstance<py::str>(params))
    return verify::load_parameter_set_or_scenario(params.cast<std::string>(),
                                                  ParameterSetChecks{.weights_sum_to_one = weights_sum_to_one});
  return params.cast<ParameterSet>();
}

void bind_verify(py::module_& m) {
  m.def(
      "falsify",
      [](const py::object& params, const std::optional<std::vector<std::string>>& claims, long budget,
         std::uint64_t seed, int threads, double time_budget, bool use_ipopt, const std::optional<Mat2>& covariance) {
        const ParameterSet ps = parameter_set_argument(params, true);
        const std::string file = py::isinstance<py::str>(params) ? params.cast<std::string>() : ps.source;
        std::vector<verify::ClaimId> ids;
        if (claims) {
          for (const std::string& c : *claims) ids.push_back(claim_argument(c));
        } else {
          const auto all = verify::all_claim_ids();
          ids.assign(all.begin(), all.end());
        }
        verify::FalsifierOptions fo;
        fo.budget = budget;
        fo.seed = seed;
        fo.threads = threads;
        fo.use_ipopt = use_ipopt;
        fo.covariance = covariance;
        fo.deadline = verify::Deadline::after(time_budget);
        StopFlag stop;
        fo.stop = &stop.requested;
        const std::vector<verify::ClaimResult> results =
            run_interruptible(stop, [&] { return verify::falsify_claims(ps, ids, fo); });
        return to_python(verify::falsify_json(ps, file, fo, time_budget, results));
      },
      py::arg("params"), py::arg("claims") = py::none(), py::kw_only(), py::arg("budget") = 20000L, py::arg("seed") = 1,
      py::arg("threads") = 0, py::arg("time_budget") = 300.0, py::arg("use_ipopt") = true,
      py::arg("covariance") = py::none(),
      "Adversarial search for counterexamples to the claims (ids; None: all) of a parameter set (a ParameterSet or "
      "a file path): the `relsafe falsify --json` document (docs/claims.md). Releases the GIL; Ctrl-C raises "
      "KeyboardInterrupt once the claims under way are searched.");
  m.def(
      "counterexample",
      [](const py::object& params, const std::string& claim, int robot, long budget, std::uint64_t seed,
         double time_budget) {
        const ParameterSet ps = parameter_set_argument(params, true);
        const std::string file = py::isinstance<py::str>(params) ? params.cast<std::string>() : ps.source;
        if (robot != 1 && robot != 2) throw InputError("robot", "", "expected 1 or 2, got " + std::to_string(robot));
        const verify::ClaimId id = claim_argument(claim);
        verify::CounterexampleOptions co;
        co.search.budget = budget;
        co.search.seed = seed;
        co.search.deadline = verify::Deadline::after(time_budget);
        StopFlag stop;  // one search: no hook to stop at before its budget or time_budget
        const verify::Counterexample cx =
            run_interruptible(stop, [&] { return verify::build_counterexample(id, ps, robot, co); });
        nlohmann::json j = verify::counterexample_json(cx, ps, file, seed, budget, time_budget);
        j["description"] = verify::describe(cx, ps);
        return to_python(j);
      },
      py::arg("params"), py::arg("claim"), py::kw_only(), py::arg("robot") = 1, py::arg("budget") = 20000L,
      py::arg("seed") = 1, py::arg("time_budget") = 300.0,
      "A readable counterexample to one claim: the counterexample.json document of `relsafe counterexample` "
      "(without the replay) plus `description`, the text of counterexample.txt. Releases the GIL; Ctrl-C is "
      "honoured when the search ends (its budget or time_budget).");

  m.def(
      "observability_map",
      [](const py::object& params, const std::string& grid, int threads, double rank_tolerance) {
        const ParameterSet ps = parameter_set_argument(params, true);
        const verify::MapGrid g = verify::parse_grid_spec(grid);
        const double variance = verify::range_variance(ps.range_noise).value;
        verify::MapOptions mo;
        mo.threads = threads;
        mo.rank_tolerance = rank_tolerance;
        StopFlag stop;  // the map has no hook to stop at; it is computed in one piece (fast)
        const verify::ObservabilityMap map = run_interruptible(
            stop, [&] { return verify::compute_observability_map(ps.layout_for(0), variance, g, mo); });
        py::dict d;
        d["x"] = axis_values(g.x);
        d["y"] = axis_values(g.y);
        d["psi_deg"] = axis_values(g.psi_deg);
        d["range_variance"] = variance;
        d["lambda1"] = grid_array(map.lambda1, g);
        d["lambda2"] = grid_array(map.lambda2, g);
        d["lambda3"] = grid_array(map.lambda3, g);
        d["crlb_position"] = grid_array(map.crlb_position, g);
        d["rank"] = grid_array(map.rank, g);
        d["flags"] = grid_array(map.flags, g);
        return d;
      },
      py::arg("params"), py::arg("grid") = "", py::kw_only(), py::arg("threads") = 0,
      py::arg("rank_tolerance") = verify::kDefaultRankTolerance,
      "The observability map of robot 1's tag layout (docs/observability.md) over a grid spec "
      "'x=LO:HI:N,y=LO:HI:N,psi=LO:HI:N' (psi in degrees; axes not named keep x, y = -4:4:161, psi = 0:315:8): "
      "arrays of shape (n_psi, n_y, n_x) of the information matrix's eigenvalues, the position CRLB, the "
      "numerical rank and the exact degeneracy flags; range variance from sensors.range_noise. Releases the GIL.");
}

}  // namespace relsafe::python
