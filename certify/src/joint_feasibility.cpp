#include "relsafe/certify/joint_feasibility.hpp"

#include <fmt/format.h>

#include <cmath>

#include "relsafe/certify/interval.hpp"

namespace relsafe::certify {

namespace {

/// "v = 0 is admitted by a neighbour at p̂ with d ≤ ‖p̂‖ ≤ ρ_max": 0 ≤ b(p̂) (case 1).
template <class T>
verify::ClaimValues<T> zero_admitted_claim(Family family, const ConditionParams<T>& c, const T& rho_max, const T& d,
                                           const T* x) {
  verify::ClaimValues<T> out;
  const Vec2T<T> p_hat(x[0], x[1]);
  out.hypothesis("d^2 <= |p_hat|^2 (neighbour at distance >= d)", d * d, verify::squared_norm(p_hat));
  out.hypothesis("|p_hat|^2 <= rho_max^2 (estimate in D)", verify::squared_norm(p_hat), rho_max * rho_max);
  out.conclusion = {"0 <= b(p_hat) (v = 0 satisfies the half-plane)", false, T(0),
                    family_halfplane(family, p_hat, c).b};
  out.quantity(p_hat);
  return out;
}

/// The same along the ray p_hat = (r, 0), d <= r <= rho_max: for a family whose b depends on p_hat only through
/// |p_hat| (radial_rhs), b over the annulus is b over this segment, and the proof does not lose the boundary |p_hat| = d.
template <class T>
verify::ClaimValues<T> zero_admitted_on_ray(Family family, const ConditionParams<T>& c, const T& d, const T* x) {
  verify::ClaimValues<T> out;
  const Vec2T<T> p_hat(x[0], T(0));
  out.hypothesis("d <= |p_hat| (neighbour at distance >= d)", d, x[0]);
  out.conclusion = {"0 <= b(p_hat) (v = 0 satisfies the half-plane)", false, T(0),
                    family_halfplane(family, p_hat, c).b};
  out.quantity(p_hat);
  return out;
}

/// Families of conditions.hpp whose b uses p_hat only through |p_hat|^2 (barrier_h) or |p_hat|.
bool radial_rhs(Family family) {
  switch (family) {
    case Family::cor1:
    case Family::prop1:
    case Family::prop2:
    case Family::thm5:
    case Family::thm5_decay:
    case Family::thm6: return true;
    default: return false;
  }
}

std::string point_text(const Vec2& p) { return fmt::format("({}, {})", p(0), p(1)); }

/// The candidate with the largest checked violation (a counterexample first).
void keep_worst(std::optional<verify::ExactEvaluation>& best, Vec2& best_at, const verify::ExactEvaluation& ev,
                const Vec2& at) {
  if (!ev.counterexample()) return;
  if (!best || !best->counterexample() || ev.violation > best->violation) {
    best = ev;
    best_at = at;
  }
}

/// Points just beyond d on the four axis directions: where the families' b is smallest, and the box's support
/// smallest for a box centred at 0.
std::vector<Vec2> axis_points(double d) {
  const double r = d * (1.0 + 1e-12);
  return {Vec2(r, 0.0), Vec2(0.0, r), Vec2(-r, 0.0), Vec2(0.0, -r)};
}

bool box_contains_zero(const VelocityBox& box) {
  return box.lo(0) <= 0.0 && 0.0 <= box.hi(0) && box.lo(1) <= 0.0 && 0.0 <= box.hi(1);
}

}  // namespace

double default_joint_distance(const ParameterSet& ps, int robot) {
  return 2 * family_constants(Family::cor1, ps, robot).R;
}

std::optional<double> crowding_limit(Family family, const ParameterSet& ps, int robot) {
  const ConditionParams<double> c = family_constants(family, ps, robot);
  auto b = [&](double r) { return family_halfplane<double>(family, Vec2(r, 0.0), c).b; };
  if (b(0.0) >= 0.0) return 0.0;
  if (b(ps.rho_max) < 0.0) return std::nullopt;
  double lo = 0.0, hi = ps.rho_max;  // b(lo) < 0 <= b(hi)
  for (int it = 0; it < 200 && std::nextafter(lo, hi) < hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (b(mid) < 0.0 ? lo : hi) = mid;
  }
  return hi;
}

verify::ExactEvaluation check_opposite_neighbours(Family family, const ParameterSet& ps, int robot, double d,
                                                  const Vec2& p_hat) {
  const ConditionParams<Interval> ci = family_constants(family, ps, robot).cast<Interval>();
  const Vec2 q = -p_hat + Vec2::Zero();  // exact (and no -0)
  verify::ExactEvaluation ev;
  ev.in_domain = std::abs(p_hat(0)) <= ps.rho_max && std::abs(p_hat(1)) <= ps.rho_max;
  ev.hypotheses_hold = ev.in_domain;
  auto add = [&ev](const char* name, const Interval& lhs, const Interval& rhs, bool holds) {
    ev.hypotheses.push_back({name, false, interval_text(lhs), interval_text(rhs), lhs.lo(), rhs.lo(), holds});
    ev.hypotheses_hold = ev.hypotheses_hold && holds;
  };
  Interval b_sum;
  {
    RoundingGuard guard;  // released before anything is printed
    const Interval di(d), rho(ps.rho_max);
    const Vec2T<Interval> p1(Interval(p_hat(0)), Interval(p_hat(1))), p2(Interval(q(0)), Interval(q(1)));
    const HalfPlane<Interval> h1 = family_halfplane(family, p1, ci), h2 = family_halfplane(family, p2, ci);
    const Interval n1 = verify::squared_norm(p1), n2 = verify::squared_norm(p2);
    add("d^2 <= |p_hat_1|^2", di * di, n1, certainly_le(di * di, n1));
    add("d^2 <= |p_hat_2|^2", di * di, n2, certainly_le(di * di, n2));
    add("|p_hat_1|^2 <= rho_max^2", n1, rho * rho, certainly_le(n1, rho * rho));
    const Interval s0 = h1.a(0) + h2.a(0), s1 = h1.a(1) + h2.a(1);
    const bool opposite = s0.lo() == 0.0 && s0.hi() == 0.0 && s1.lo() == 0.0 && s1.hi() == 0.0;
    add("a_1 + a_2 = 0 (opposite normals)", Interval(0), Interval(0), opposite);
    b_sum = h1.b + h2.b;
  }
  ev.conclusion = {"0 <= b_1 + b_2 (else a_1^T v <= b_1 and a_2^T v = -a_1^T v <= b_2 have no common v)",
                   false,
                   "0",
                   interval_text(b_sum),
                   0.0,
                   b_sum.lo(),
                   b_sum.lo() >= 0.0};
  ev.violated = b_sum.hi() < 0.0;
  ev.violation = -b_sum.hi();
  ev.violation_exact = interval_text(-b_sum);
  ev.quantities = {{"neighbour_1", point_text(p_hat)}, {"neighbour_2", point_text(q)}};
  ev.coordinates = {fmt::format("{}", p_hat(0)), fmt::format("{}", p_hat(1))};
  return ev;
}

JointFeasibility decide_joint_feasibility(Family family, const ParameterSet& ps, int robot,
                                          const JointFeasibilityOptions& jo, const ProverOptions& opt) {
  JointFeasibility out;
  out.family = family;
  out.robot = robot;
  out.k_max = jo.k_max;
  out.distance = jo.distance.value_or(default_joint_distance(ps, robot));
  out.crowding_limit = crowding_limit(family, ps, robot);
  const double d = out.distance;
  const ConditionParams<Interval> ci = family_constants(family, ps, robot).cast<Interval>();
  std::string case1;

  // Case 1 (k >= 2 needs it): v = 0 admitted by every neighbour of the annulus.
  if (jo.k_max >= 2) {
    BoxProblem problem;
    const Interval rho(ps.rho_max), di(d);
    if (radial_rhs(family)) {
      problem.lo = {d};
      problem.hi = {ps.rho_max};
      problem.evaluate = [family, ci, di](const Interval* x) { return zero_admitted_on_ray(family, ci, di, x); };
    } else {
      problem.lo = {-ps.rho_max, -ps.rho_max};
      problem.hi = {ps.rho_max, ps.rho_max};
      problem.evaluate = [family, ci, rho, di](const Interval* x) {
        return zero_admitted_claim(family, ci, rho, di, x);
      };
    }
    problem.confirm = [&](std::span<const double> x, std::optional<verify::ExactEvaluation>& exact) {
      exact = check_opposite_neighbours(family, ps, robot, d, Vec2(x[0], x.size() > 1 ? x[1] : 0.0));
      return exact->counterexample();
    };
    const ProverResult r = prove(problem, opt);
    out.boxes += r.boxes;
    out.coverage = r.coverage;
    out.stopped_by = r.stopped_by;
    if (r.status == ProofStatus::proved && box_contains_zero(ps.limits.v)) {
      out.status = ProofStatus::proved;
      out.largest_proved_k = jo.k_max;
      out.margin = r.certified_margin;
      out.method = fmt::format(
          "v = 0 in U_ad satisfies every half-plane: 0 <= b(p_hat) for d <= |p_hat| <= rho_max, by interval branch and "
          "bound over p_hat (CGAL Interval_nt, {} boxes)",
          r.boxes);
      return out;
    }
    if (r.status == ProofStatus::falsified && r.exact) {
      out.status = ProofStatus::falsified;
      out.failing_k = 2;
      // The most telling witness: the worst of the prover's and the points just beyond d (b grows with |p_hat|).
      const std::vector<double> w = verify::approximations(r.witness);
      Vec2 p0(w[0], w.size() > 1 ? w[1] : 0.0);
      keep_worst(out.exact, p0, *r.exact, p0);
      for (const Vec2& at : axis_points(d))
        keep_worst(out.exact, p0, check_opposite_neighbours(family, ps, robot, d, at), at);
      out.witness = {p0, Vec2(-p0 + Vec2::Zero())};
      out.margin = -out.exact->violation;
      case1 =
          "two neighbours on opposite sides (a_2 = -a_1) with b_1 + b_2 < 0, checked in interval arithmetic at the point";
    } else if (r.status == ProofStatus::proved) {
      case1 = "0 <= b(p_hat) on the annulus is proved but v = 0 is not in U_ad: the argument does not apply";
    } else {
      case1 = fmt::format("0 <= b(p_hat) on the annulus undecided (stopped by the {})", r.stopped_by);
    }
  }

  // Case 3: one neighbour, the box's support function (qp.feasible over d <= |p_hat| <= rho_max).
  const ProverResult one = prove_qp_feasible(family, ps, robot, opt, d);
  out.boxes += one.boxes;
  if (one.status == ProofStatus::proved) {
    out.largest_proved_k = 1;
  } else if (one.status == ProofStatus::falsified && one.exact) {
    out.status = ProofStatus::falsified;
    out.failing_k = 1;
    out.largest_proved_k = 0;
    out.exact.reset();
    Vec2 p0(verify::approximations(one.witness)[0], verify::approximations(one.witness)[1]);
    keep_worst(out.exact, p0, *one.exact, p0);
    for (const Vec2& at : axis_points(d))
      keep_worst(out.exact, p0, check_qp_feasibility_at(family, ps, robot, at, d), at);
    out.witness = {p0};
    out.margin = -out.exact->violation;
    case1 =
        "one neighbour already leaves no admissible input: b(p_hat) - min over U_ad of p_hat^T v < 0, checked in "
        "interval arithmetic at the point";
  }
  if (jo.k_max == 1) {
    out.status = one.status == ProofStatus::falsified && !one.exact ? ProofStatus::unknown : one.status;
    out.coverage = one.coverage;
    out.stopped_by = one.stopped_by;
    if (out.status == ProofStatus::proved) out.margin = one.certified_margin;
  }
  out.method = fmt::format(
      "{}{}one neighbour: interval branch and bound over p_hat of b(p_hat) - min over U_ad of "
      "p_hat^T v >= 0 ({}, {} boxes)",
      case1, case1.empty() ? "" : "; ", proof_status_name(one.status), one.boxes);
  return out;
}

}  // namespace relsafe::certify
