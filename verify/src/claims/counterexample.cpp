#include "relsafe/verify/counterexample.hpp"

#include <fmt/format.h>

#include "relsafe/core/random.hpp"
#include "relsafe/sim/parameter_schema.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace relsafe::verify {

namespace {

bool same_value(const ExactNumber& a, const ExactNumber& b) {
  if (a.is_ratio() && b.is_ratio()) return a.num == b.num && a.den == b.den;
  return a.approx == b.approx && a.is_ratio() == b.is_ratio();
}

/// Coordinates: snapped ones exactly as rationals, the others as the optimizer's doubles.
std::vector<ExactNumber> combine(const std::vector<ExactNumber>& snapped, const std::vector<bool>& fixed,
                                 const std::vector<double>& x) {
  std::vector<ExactNumber> out;
  for (std::size_t i = 0; i < x.size(); ++i) out.push_back(fixed[i] ? snapped[i] : ExactNumber::of_double(x[i]));
  return out;
}

const char* quantity_meaning(const std::string& name) {
  if (name == "p_hat") return "estimate of the other robot's position, own frame";
  if (name == "e") return "estimation error e = p - p_hat";
  if (name == "p") return "true relative position";
  if (name == "v") return "this robot's body-frame velocity";
  if (name == "q") return "second point of D";
  return "";
}

}  // namespace

Counterexample build_counterexample(ClaimId id, const ParameterSet& ps, int robot, const CounterexampleOptions& opt) {
  Counterexample cx;
  const bool everywhere = claim_form(id) == ClaimForm::everywhere;
  if (id == ClaimId::thm6_markov) {
    cx.claim = make_claim(id, ps, robot);
    cx.search = falsify(cx.claim, opt.search);
    cx.note = "thm6.markov is a statement about distributions; see the Markov report of `relsafe falsify`";
    return cx;
  }
  if (everywhere) {
    ClaimOptions o;
    o.truth_in_safe_set = true;
    cx.claim = make_claim(id, ps, robot, o);
    cx.search = falsify(cx.claim, opt.search);
    cx.truth_in_safe_set = true;
    if (cx.search.verdict != Verdict::falsified) {
      cx.claim = make_claim(id, ps, robot);
      cx.search = falsify(cx.claim, opt.search);
      cx.truth_in_safe_set = false;
      cx.note = "no counterexample with the truth in C; the witness has |p| < 2R (already in collision)";
    }
  } else {
    cx.claim = make_claim(id, ps, robot);
    cx.search = falsify(cx.claim, opt.search);
  }
  if (cx.search.verdict != Verdict::falsified) {
    cx.witness = cx.search.witness;
    if (cx.search.exact) cx.exact = *cx.search.exact;
    if (cx.note.empty()) cx.note = "no counterexample found";
    return cx;
  }
  cx.found = true;
  const Claim& claim = cx.claim;
  const std::size_t n = claim.variables.size();
  std::vector<ExactNumber> cur = cx.search.witness;
  ExactEvaluation best = *cx.search.exact;
  const double target = opt.keep_fraction * best.violation;
  // First, all coordinates at once on the grid 1/D for small D (this keeps points that sit exactly on
  // the boundary of the hypotheses, like Example 1's |e| = gamma and |v| = kb); accepted if the exact
  // check still finds a counterexample with 90% of the violation.
  auto on_grid = [&](const std::vector<ExactNumber>& x, std::int64_t D) {
    std::vector<ExactNumber> out;
    for (std::size_t i = 0; i < n; ++i) {
      const double lo = claim.variables[i].lo, hi = claim.variables[i].hi;
      auto k = static_cast<std::int64_t>(std::llround(x[i].approx * static_cast<double>(D)));
      if (static_cast<double>(k) < lo * static_cast<double>(D))
        k = static_cast<std::int64_t>(std::ceil(lo * static_cast<double>(D)));
      if (static_cast<double>(k) > hi * static_cast<double>(D))
        k = static_cast<std::int64_t>(std::floor(hi * static_cast<double>(D)));
      out.push_back(ExactNumber::ratio(k, D));
    }
    return out;
  };
  for (std::int64_t D : {1, 2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 25, 32, 50, 64, 100}) {
    const std::vector<ExactNumber> g = on_grid(cur, D);
    const ExactEvaluation ev = evaluate_exactly(claim, g);
    if (ev.counterexample() && ev.violation >= 0.9 * best.violation) {
      cx.witness = g;
      cx.exact = ev;
      return cx;
    }
  }
  std::vector<bool> fixed(n, false);
  long& evals = cx.simplify_evaluations;
  Rng rng(claim_seed(opt.search.seed, id, robot) ^ 0x5EEDu);
  constexpr int kRestarts = 4;  // re-maximizations from random values of the coordinates not yet snapped
  for (std::size_t i = 0; i < n; ++i) {
    const double lo = claim.variables[i].lo, hi = claim.variables[i].hi;
    const double width = hi - lo;
    const double xi = cur[i].approx;
    std::vector<ExactNumber> tried;
    bool accepted = false;
    for (int k = 0; k <= 50 && !accepted && evals < opt.simplify_budget; ++k) {
      if (opt.search.deadline.passed()) {  // the witness stays exact; it is only less simple
        cx.note = "the time budget stopped the simplification of the witness";
        break;
      }
      const double delta = width * std::ldexp(1.0, -k);
      const ExactNumber q = simplest_rational_between(std::max(lo, xi - delta), std::min(hi, xi + delta));
      if (!q.is_ratio()) break;
      if (std::any_of(tried.begin(), tried.end(), [&](const ExactNumber& t) { return same_value(t, q); })) continue;
      tried.push_back(q);
      std::vector<bool> trial_fixed = fixed;
      trial_fixed[i] = true;
      std::vector<ExactNumber> trial = cur;
      trial[i] = q;
      const bool all_fixed = std::find(trial_fixed.begin(), trial_fixed.end(), false) == trial_fixed.end();
      for (int attempt = 0; attempt <= (all_fixed ? 0 : kRestarts) && !accepted; ++attempt) {
        std::vector<double> x = approximations(trial);
        std::vector<ExactNumber> candidate = trial;
        if (!all_fixed) {
          if (attempt > 0)
            for (std::size_t j = 0; j < n; ++j)
              if (!trial_fixed[j]) x[j] = rng.uniform(claim.variables[j].lo, claim.variables[j].hi);
          // Re-maximize over the coordinates not yet snapped, just inside the hypotheses.
          std::array<bool, 8> mask{};
          for (std::size_t j = 0; j < n; ++j) mask[j] = trial_fixed[j];
          const std::vector<double> xr = maximize_violation_locally(claim, x, std::span<const bool>(mask.data(), n),
                                                                    1e-12, 600, evals, opt.search.deadline);
          candidate = combine(trial, trial_fixed, xr);
        }
        const ExactEvaluation ev = evaluate_exactly(claim, candidate);
        if (ev.counterexample() && ev.violation >= target) {
          cur = candidate;
          best = ev;
          accepted = true;
        }
      }
      if (!accepted && same_value(q, cur[i])) break;  // the current value is already the simplest at this scale
    }
    fixed[i] = true;  // keep whatever value it has now
  }
  cx.witness = cur;
  cx.exact = best;
  return cx;
}

std::string describe(const Counterexample& cx, const ParameterSet& ps) {
  const Claim& c = cx.claim;
  std::string s;
  const std::string head = fmt::format("{} (robot {}) on {}", claim_name(c.id), c.robot, ps.name);
  if (c.id == ClaimId::thm6_markov) return head + ": " + cx.note + "\n";
  s += fmt::format("{}: {}\n", head,
                   cx.found ? "COUNTEREXAMPLE (checked in exact arithmetic)" : "no counterexample found");
  s += fmt::format("  claim: {}\n", c.statement);
  const ConditionParams<double>& k = c.constants.condition;
  s += fmt::format(
      "  constants: R = {}, alpha = {}, w = {}, gamma = {}, kb = {}, eta = {}, M = {}, Mdot = {}, gamma_h = {}, m1 = {}, "
      "m2 = {}, rho_max = {}\n",
      k.R, k.alpha, k.w, k.gamma, k.kb, k.eta, k.M, k.Mdot, k.gamma_h, k.m1, k.m2, c.constants.rho_max);
  s += fmt::format("  U_ad = [{}, {}] x [{}, {}]   (constants are the exact binary values of these decimals)\n",
                   ps.limits.v.lo(0), ps.limits.v.hi(0), ps.limits.v.lo(1), ps.limits.v.hi(1));
  if (cx.truth_in_safe_set)
    s += "  searched with the extra hypothesis p in C, so that the replay starts out of collision\n";
  if (!cx.note.empty()) s += fmt::format("  note: {}\n", cx.note);
  if (cx.witness.empty()) return s;
  s += "  instance (exact):\n";
  for (const auto& [name, value] : cx.exact.quantities)
    s += fmt::format("    {:<6} = {:<24} {}\n", name, value, quantity_meaning(name));
  for (std::size_t i = 0; i < c.variables.size(); ++i)
    if (c.variables[i].name == "c")
      s += fmt::format("    c      = {:<24} circle chart coordinate of p\n", to_string(cx.witness[i]));
  s += fmt::format("  hypotheses ({}):\n", cx.exact.hypotheses_hold ? "all hold exactly" : "NOT all hold");
  if (!c.domain_notes.empty())
    s += fmt::format("    [{}] {}\n", cx.exact.in_domain ? "holds" : "FAILS", c.domain_notes.front());
  // Long exact values (the binary expansion of a decimal constant) get their decimal approximation too.
  auto side = [](const std::string& exact, double approx) {
    return exact.size() > 24 ? fmt::format("{} (~{:.6g})", exact, approx) : exact;
  };
  for (const auto& h : cx.exact.hypotheses)
    s += fmt::format("    [{}] {}:   {} {} {}\n", h.holds ? "holds" : "FAILS", h.name, side(h.lhs, h.lhs_approx),
                     h.by_construction ? "=" : "<=", side(h.rhs, h.rhs_approx));
  const ExactSides& cc = cx.exact.conclusion;
  s += "  conclusion:\n";
  s += fmt::format("    [{}] {}:   {} <= {}", cc.holds ? "holds" : "FAILS", cc.name, side(cc.lhs, cc.lhs_approx),
                   side(cc.rhs, cc.rhs_approx));
  if (cx.exact.violated) s += fmt::format("   violated by {}", cx.exact.violation_exact);
  s += "\n";
  return s;
}

std::string parameter_set_yaml(const ParameterSet& ps, bool without_range_noise) {
  ParameterSet written = ps;
  if (without_range_noise) written.range_noise = NoiseModel::none();
  return parameter_set_yaml_text(written);
}

namespace {

std::string indent(const std::string& text, const std::string& pad) {
  std::string out;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    out += pad + text.substr(start, end == std::string::npos ? std::string::npos : end - start + 1);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

}  // namespace

ReplayResult replay_counterexample(const Counterexample& cx, const ParameterSet& ps, const ReplayOptions& opt) {
  ReplayResult rr;
  const ClaimForm form = claim_form(cx.claim.id);
  if (!cx.found || (form != ClaimForm::boundary && form != ClaimForm::everywhere)) {
    rr.summary = "nothing to replay: only a counterexample of a boundary or everywhere claim can be replayed";
    return rr;
  }
  // Named points of the witness: p_hat, e, p, v (quantities 0..3), in double.
  const std::vector<double> x = approximations(cx.witness);
  const ClaimValues<double> vals = evaluate(cx.claim, x);
  const Vec2 e = vals.quantities[1];
  Vec2 p = vals.quantities[2];
  const Vec2 v = vals.quantities[3];
  const double two_R = 2.0 * ps.R;
  // Start at ≥ 2R (the scenario loader requires initial conditions in C): scale p outwards if needed.
  double s = 1.0;
  if (p.norm() < two_R) s = two_R / p.norm();
  while ((s * p).norm() < two_R) s *= 1.0 + 1e-12;
  rr.start_scale = s;
  p *= s;

  Scenario& sc = rr.scenario;
  sc.name = fmt::format("replay-{}", claim_name(cx.claim.id));
  sc.description = fmt::format("Replay of a counterexample to {} on {}", claim_name(cx.claim.id), ps.name);
  sc.source = "relsafe counterexample";
  sc.params = ps;
  sc.params.range_noise = NoiseModel::none();
  const double D = 100.0;  // horizon of the proportional reference: v_ref = v (1 − travelled/(|v| D))
  sc.start[0] = Pose2{Vec2::Zero(), 0.0};
  sc.start[1] = Pose2{p, std::numbers::pi};
  for (int i = 0; i < 2; ++i) {
    sc.tasks[static_cast<std::size_t>(i)].goal = sc.start[static_cast<std::size_t>(i)];
    sc.tasks[static_cast<std::size_t>(i)].goal.p += rotation(sc.start[static_cast<std::size_t>(i)].psi) * v * D;
  }
  sc.controller.kind = ControllerKind::proportional;
  sc.controller.Kp = Vec3::Constant(1.0 / D);
  sc.estimator.kind = EstimatorKind::offset;
  sc.estimator.offset_error = {e, e};
  sc.estimator.Ts = opt.Ts;
  sc.estimator.init = InitialEstimate::truth;
  sc.noise.velocity_linear = NoiseModel::none();
  sc.noise.velocity_angular = NoiseModel::none();
  sc.noise.position_feedback = NoiseModel::none();
  sc.filter.family = claim_family(cx.claim.id);
  sc.filter.activation_range = 1e9;  // always active
  sc.duration = opt.duration;
  sc.runs = 1;
  sc.seed = 1;

  const RunResult run = simulate_run(sc, sc.seed, true);
  rr.min_distance = run.summary.min_distance;
  rr.collision = run.summary.collision_steps > 0;
  for (const StepRecord& st : run.steps) {
    ReplayRow row;
    row.t = st.t;
    row.distance = st.distance;
    for (int i = 0; i < 2; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const Vec2 p_true = st.rel_true[k].head<2>();
      const HalfPlane<double> at_truth = cor1_halfplane<double>(p_true, sc.params.condition_params(i));
      row.boundary_value[k] = p_true.dot(st.v[k]);  // (4.19)
      row.cor1_rhs[k] = at_truth.b;                 // (4.5)
      row.estimate_constraint[k] = st.constraint_value[k];
      row.v[k] = st.v[k];
      row.position[k] = st.pose[k].p;
    }
    if (rr.time_below_2R < 0.0 && st.distance < two_R) rr.time_below_2R = st.t;
    if (st.distance <= two_R * (1.0 + 1e-6)) {
      const double b = std::max(row.boundary_value[0], row.boundary_value[1]);
      if (!rr.boundary_condition_failed || b > rr.max_boundary_value) rr.max_boundary_value = b;
      rr.boundary_condition_failed = rr.boundary_condition_failed || b > 0.0;
    }
    rr.rows.push_back(row);
  }

  rr.scenario_yaml = fmt::format(
      "# {}\n# Re-run with: relsafe simulate <this file>\n"
      "name: {}\ndescription: {}\nparams:\n{}"
      "robots:\n"
      "  - {{start: [{}, {}, {}], goal: [{}, {}, {}]}}\n"
      "  - {{start: [{}, {}, {}], goal: [{}, {}, {}]}}\n"
      "controller: {{kind: proportional, Kp: [{}, {}, {}]}}\n"
      "estimator: {{kind: offset, error: [[{}, {}], [{}, {}]], Ts: {}, init: {{kind: truth}}}}\n"
      "noise: {{velocity: {{kind: none}}, position_feedback: {{kind: none}}}}\n"
      "filter: {{family: {}, activation_range: {}}}\n"
      "simulation: {{duration: {}, runs: 1, seed: 1}}\n",
      sc.description, sc.name, sc.description, indent(parameter_set_yaml(sc.params, true), "  "), sc.start[0].p(0),
      sc.start[0].p(1), sc.start[0].psi, sc.tasks[0].goal.p(0), sc.tasks[0].goal.p(1), sc.tasks[0].goal.psi,
      sc.start[1].p(0), sc.start[1].p(1), sc.start[1].psi, sc.tasks[1].goal.p(0), sc.tasks[1].goal.p(1),
      sc.tasks[1].goal.psi, sc.controller.Kp(0), sc.controller.Kp(1), sc.controller.Kp(2), e(0), e(1), e(0), e(1),
      sc.estimator.Ts, family_name(sc.filter.family), sc.filter.activation_range, sc.duration);

  std::string words = fmt::format(
      "Both robots start {:.4g} m apart (2R = {:g}), each estimating the other at p_hat = p - e with the witness's "
      "error e = ({:.4g}, {:.4g}) in its own frame, and filter their reference v = ({:.4g}, {:.4g}) with {}. ",
      p.norm(), two_R, e(0), e(1), v(0), v(1), family_name(sc.filter.family));
  if (rr.time_below_2R >= 0.0)
    words += fmt::format("The true distance drops below 2R at t = {:.3g} s (minimum {:.4g} m): a collision. ",
                         rr.time_below_2R, rr.min_distance);
  else words += fmt::format("The true distance stays at or above 2R (minimum {:.4g} m). ", rr.min_distance);
  if (rr.boundary_condition_failed)
    words += fmt::format(
        "On the boundary |p| = 2R the applied input has p^T v = {:.4g} > 0: the Nagumo condition "
        "(4.19) fails.",
        rr.max_boundary_value);
  if (s != 1.0) words += fmt::format(" (The witness's p was scaled by {:.6g} to start in C.)", s);
  rr.summary = words;
  return rr;
}

}  // namespace relsafe::verify
