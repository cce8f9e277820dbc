#include "relsafe/certify/feasibility.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "relsafe/verify/claims.hpp"

namespace relsafe::certify {

std::vector<Family> feasibility_families() {
  return {Family::cor1, Family::prop1, Family::prop2, Family::thm5, Family::thm6, Family::thm5_decay};
}

ConditionParams<double> family_constants(Family family, const ParameterSet& ps, int robot) {
  for (verify::ClaimId id : verify::all_claim_ids())
    if (verify::claim_form(id) == verify::ClaimForm::everywhere && verify::claim_family(id) == family)
      return verify::claim_constants(id, ps, robot).condition;
  return ps.condition_params(robot - 1);
}

namespace {

/// The margin at the estimate r·u, u = (cos θ, sin θ) of a sampled direction (computed once per direction).
double margin_at(Family family, double r, const Vec2& u, const ConditionParams<double>& c, const VelocityBox& box) {
  return qp_feasibility_margin<double>(family, Vec2(r * u(0), r * u(1)), c, box);
}

/// Largest radius in [lo, hi] with pred(r) true, given pred(lo) true and pred(hi) false (bisection). Once the
/// midpoint rounds to lo or hi the remaining steps change nothing (pred(lo) holds throughout, and a midpoint
/// equal to hi either moves lo there or leaves the state as it is), so the search stops there.
template <class Pred>
double last_true(double lo, double hi, Pred pred) {
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    const bool ends = mid == lo || mid == hi;
    (pred(mid) ? lo : hi) = mid;
    if (ends) break;
  }
  return lo;
}

/// The signs of the sampled margins along one direction u, at the grid's radii r_i = ρ_max·i/radii.
struct RaySigns {
  int last_negative = -1;      ///< the largest i with φ(r_i u) < 0 (−1: none)
  int first_nonnegative = -1;  ///< the smallest i with φ(r_i u) ≥ 0 (radii + 1: none)
};

/// The grid's sampled margins, read once per sample (the profile and the radii use the same grid).
class SampleGrid {
 public:
  SampleGrid(Family family, const ConditionParams<double>& c, const VelocityBox& box, double rho_max, int radii)
      : family_(family), c_(c), ci_(c.cast<Interval>()), box_(box), rho_max_(rho_max), radii_(radii) {}

  double radius(int i) const { return rho_max_ * i / radii_; }
  double margin(int i, const Vec2& u) const { return margin_at(family_, radius(i), u, c_, box_); }

  /// The same signs as margin(i, u) for i = 0..radii, without evaluating every sample: a run of radii
  /// [a, b] is decided at once where the margin over the segment {r u : r ∈ [r_a, r_b]}, the same formula in
  /// intervals, has one sign. That is sound for the double samples: each r_i of the run lies in [r_a, r_b]
  /// (the radius expression is nondecreasing in i), so its rounded point (r_i u_x, r_i u_y) lies in the
  /// segment's outward-rounded box, and every operation rounded to nearest lies in the outward-rounded
  /// interval of the same operation on intervals that contain its operands — so the interval encloses
  /// every double margin of the run and the sign of each is the interval's.
  RaySigns signs(const Vec2& u) const {
    RaySigns s;
    s.first_nonnegative = radii_ + 1;
    classify(0, radii_, u, s);
    return s;
  }

 private:
  static constexpr int kPointwise = 8;  ///< runs shorter than this are sampled one by one

  static void mark(int a, int b, bool negative, RaySigns& s) {
    if (negative) s.last_negative = std::max(s.last_negative, b);
    else s.first_nonnegative = std::min(s.first_nonnegative, a);
  }
  void classify(int a, int b, const Vec2& u, RaySigns& s) const {
    if (b - a + 1 < kPointwise) {
      for (int i = a; i <= b; ++i) mark(i, i, margin(i, u) < 0, s);
      return;
    }
    const double ra = radius(a), rb = radius(b);  // (in round-to-nearest, as the samples)
    Interval phi;
    {
      RoundingGuard guard;
      const Interval r(ra, rb);
      const Vec2T<Interval> p(r * Interval(u(0)), r * Interval(u(1)));
      phi = qp_feasibility_margin<Interval>(family_, p, ci_, box_);
    }
    if (phi.lo() >= 0.0) {
      mark(a, b, false, s);
    } else if (phi.hi() < 0.0) {
      mark(a, b, true, s);
    } else {
      const int mid = a + (b - a) / 2;
      classify(a, mid, u, s);
      classify(mid + 1, b, u, s);
    }
  }

  Family family_;
  ConditionParams<double> c_;
  ConditionParams<Interval> ci_;
  VelocityBox box_;
  double rho_max_;
  int radii_;
};

}  // namespace

FeasibilityRegion analyze_qp_feasibility(Family family, const ParameterSet& ps, int robot, int directions, int radii,
                                         FeasibilityOutput output) {
  FeasibilityRegion out;
  out.family = family;
  out.robot = robot;
  out.directions = directions;
  const ConditionParams<double> c = family_constants(family, ps, robot);
  const VelocityBox& box = ps.limits.v;
  out.two_R = 2 * c.R;
  out.two_R_minus_gamma = 2 * c.R - c.gamma;
  std::vector<double> thetas(static_cast<std::size_t>(directions));
  std::vector<Vec2> units(static_cast<std::size_t>(directions));
  for (int j = 0; j < directions; ++j) {
    const auto sj = static_cast<std::size_t>(j);
    thetas[sj] = 2 * std::numbers::pi * j / directions;
    units[sj] = Vec2(std::cos(thetas[sj]), std::sin(thetas[sj]));
  }
  const SampleGrid grid(family, c, box, ps.rho_max, radii);
  // Per direction, the signs of its sampled margins: from every sample with the radial profile, else by runs.
  std::vector<RaySigns> rays(units.size(), RaySigns{-1, radii + 1});
  if (output == FeasibilityOutput::profile_and_radii) {
    for (int i = 0; i <= radii; ++i) {
      RadialProfileRow row{grid.radius(i), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()};
      for (int j = 0; j < directions; ++j) {
        const auto sj = static_cast<std::size_t>(j);
        const double m = grid.margin(i, units[sj]);
        row.margin_min = std::min(row.margin_min, m);
        row.margin_max = std::max(row.margin_max, m);
        if (m < 0) rays[sj].last_negative = i;
        else rays[sj].first_nonnegative = std::min(rays[sj].first_nonnegative, i);
      }
      out.profile.push_back(row);
    }
  } else {
    for (std::size_t j = 0; j < units.size(); ++j) rays[j] = grid.signs(units[j]);
  }
  // worst direction: per direction, the largest sampled radius that is infeasible, refined by bisection
  const double dr = ps.rho_max / radii;
  for (int j = 0; j < directions; ++j) {
    const Vec2& u = units[static_cast<std::size_t>(j)];
    const int last = rays[static_cast<std::size_t>(j)].last_negative;
    if (last < 0) continue;
    double r = grid.radius(last);
    if (last < radii) r = last_true(r, r + dr, [&](double x) { return margin_at(family, x, u, c, box) < 0; });
    if (r > out.infeasible_radius_worst) {
      out.infeasible_radius_worst = r;
      out.worst_direction_deg = thetas[static_cast<std::size_t>(j)] * 180 / std::numbers::pi;
    }
  }
  // best direction: every direction infeasible for all radii up to r (the rows before the first sample ≥ 0)
  int all_infeasible = radii;
  for (const RaySigns& s : rays) all_infeasible = std::min(all_infeasible, s.first_nonnegative - 1);
  if (all_infeasible >= 0) {
    double r = grid.radius(all_infeasible);
    auto every = [&](double x) {
      for (const Vec2& u : units)
        if (margin_at(family, x, u, c, box) >= 0) return false;
      return true;
    };
    if (all_infeasible < radii) r = last_true(r, r + dr, every);
    out.infeasible_radius_best = r;
    double best_margin = -std::numeric_limits<double>::infinity();
    for (int j = 0; j < directions; ++j) {
      const double m = margin_at(family, r + 1e-9, units[static_cast<std::size_t>(j)], c, box);
      if (m > best_margin) {
        best_margin = m;
        out.best_direction_deg = thetas[static_cast<std::size_t>(j)] * 180 / std::numbers::pi;
      }
    }
  }
  return out;
}

std::string interval_text(const Interval& x) {
  if (x.lo() == x.hi()) return fmt::format("{}", x.lo());
  return fmt::format("[{}, {}]", x.lo(), x.hi());
}

verify::ExactEvaluation check_qp_feasibility_at(Family family, const ParameterSet& ps, int robot, const Vec2& p_hat,
                                                std::optional<double> r_min) {
  const ConditionParams<Interval> ci = family_constants(family, ps, robot).cast<Interval>();
  const Interval rho(ps.rho_max);
  const Interval pt[2] = {Interval(p_hat(0)), Interval(p_hat(1))};
  verify::ClaimValues<Interval> v;
  {
    RoundingGuard guard;  // released before anything is printed
    const Interval lower = r_min ? Interval(*r_min) : Interval(2) * ci.R;
    v = feasibility_claim(family, ci, ps.limits.v, rho, lower, !r_min, pt);
  }
  verify::ExactEvaluation ev;
  ev.in_domain = std::abs(p_hat(0)) <= ps.rho_max && std::abs(p_hat(1)) <= ps.rho_max;
  ev.hypotheses_hold = ev.in_domain;
  for (int i = 0; i < v.num_hypotheses; ++i) {
    const auto& h = v.hypotheses[static_cast<std::size_t>(i)];
    verify::ExactSides s{h.name,     false,      interval_text(h.lhs),      interval_text(h.rhs),
                         h.lhs.lo(), h.rhs.lo(), certainly_le(h.lhs, h.rhs)};
    ev.hypotheses_hold = ev.hypotheses_hold && s.holds;
    ev.hypotheses.push_back(s);
  }
  const Interval phi = v.conclusion.rhs;
  ev.conclusion = {v.conclusion.name, false, "0", interval_text(phi), 0.0, phi.lo(), phi.lo() >= 0.0};
  ev.violated = phi.hi() < 0.0;
  ev.violation = -phi.hi();
  ev.violation_exact = interval_text(-phi);
  ev.quantities = {{"p_hat", fmt::format("({}, {})", p_hat(0), p_hat(1))}};
  ev.quantities_decimal = {
      {"p_hat", fmt::format("({}, {})", verify::decimal_text(p_hat(0)), verify::decimal_text(p_hat(1)))}};
  ev.coordinates = {fmt::format("{}", p_hat(0)), fmt::format("{}", p_hat(1))};
  return ev;
}

ProverResult prove_qp_feasible(Family family, const ParameterSet& ps, int robot, const ProverOptions& opt,
                               std::optional<double> r_min) {
  const ConditionParams<double> c = family_constants(family, ps, robot);
  const ConditionParams<Interval> ci = c.cast<Interval>();
  const VelocityBox box = ps.limits.v;
  const Interval rho(ps.rho_max);
  Interval lower;
  {
    RoundingGuard guard;
    lower = r_min ? Interval(*r_min) : Interval(2) * ci.R;
  }
  BoxProblem problem;
  problem.lo = {-ps.rho_max, -ps.rho_max};
  problem.hi = {ps.rho_max, ps.rho_max};
  const bool is_2R = !r_min;
  problem.evaluate = [family, ci, box, rho, lower, is_2R](const Interval* x) {
    return feasibility_claim(family, ci, box, rho, lower, is_2R, x);
  };
  problem.confirm = [family, &ps, robot, r_min](std::span<const double> x,
                                                std::optional<verify::ExactEvaluation>& exact) {
    exact = check_qp_feasibility_at(family, ps, robot, Vec2(x[0], x[1]), r_min);
    return exact->counterexample();
  };
  return prove(problem, opt);
}

}  // namespace relsafe::certify
