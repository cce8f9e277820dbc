#include "relsafe/certify/lagrangian.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

#include "relsafe/certify/feasibility.hpp"
#include "relsafe/certify/interval_dual.hpp"
#include "relsafe/certify/reduced_claims.hpp"
#include "relsafe/verify/claim_functions.hpp"

namespace relsafe::certify {

bool is_linear_in_input(verify::ClaimId id) {
  const verify::ClaimForm f = verify::claim_form(id);
  return f == verify::ClaimForm::boundary || f == verify::ClaimForm::everywhere;
}

namespace {

/// argmin over λ ∈ [0, λ_max] of λ b + k_b‖a_c − λ a_F‖, in closed form: with A = ‖a_F‖², B = a_cᵀa_F and
/// D = ‖a_c‖² − B²/A ≥ 0, ‖a_c − λ a_F‖² = A μ² + D for μ = λ − B/A, and the derivative b + k_b A μ/√(Aμ² + D)
/// vanishes at μ = −b √(D / (A (k_b² A − b²))) when |b| < k_b √A (the function is convex in λ). Otherwise it
/// is monotone: increasing for b ≥ k_b √A (λ = 0), decreasing for b ≤ −k_b √A (λ = λ_max).
double ball_minimum(const Vec2& a_c, const Vec2& a_f, double b, double kb, double lam_max) {
  const double A = a_f.squaredNorm(), B = a_c.dot(a_f);
  const double D = std::max(0.0, a_c.squaredNorm() - B * B / A);
  const double room = kb * kb * A - b * b;
  if (!(room > 0.0)) return b > 0.0 ? 0.0 : lam_max;
  const double lam = B / A - b * std::sqrt(D / (A * room));
  return std::clamp(lam, 0.0, lam_max);
}

// The midpoint exactly as the prover's mean-value form computes it (prover.cpp, `centre`), so that a box
// and its midpoint get the same λ — the form needs f(m) and ∇f(X) of one function. A point interval
// [m, m] gives m.
double mid_of(const Interval& x) { return x.lo() + 0.5 * (x.hi() - x.lo()); }
double mid_of(const detail::IntervalDual& x) { return mid_of(x.v); }

}  // namespace

std::vector<Vec2> velocity_vertices(const Vec2& a_f, double b_f, const VelocityBox& box, double kb, const Vec2& a_c) {
  // The region's boundary lies on the box's four lines, the line a_Fᵀv = b_F and the circle ‖v‖ = k_b; a linear
  // function's maximum over it is at a point where two of them meet or where the circle's normal is a_c.
  std::vector<Vec2> points;
  const double s = a_f.norm();
  auto on_line_and_axis = [&](int axis, double at) {  // a_Fᵀv = b_F and v_axis = at
    const int other = 1 - axis;
    if (a_f(other) == 0.0) return;
    Vec2 v;
    v(axis) = at;
    v(other) = (b_f - a_f(axis) * at) / a_f(other);
    points.push_back(v);
  };
  auto on_circle_and_axis = [&](int axis, double at) {  // ‖v‖ = k_b and v_axis = at
    if (!(std::abs(at) <= kb)) return;
    const double h = std::sqrt(kb * kb - at * at);
    for (double sign : {-1.0, 1.0}) {
      Vec2 v;
      v(axis) = at;
      v(1 - axis) = sign * h;
      points.push_back(v);
    }
  };
  for (int axis = 0; axis < 2; ++axis)
    for (double at : {box.lo(axis), box.hi(axis)}) {
      on_line_and_axis(axis, at);
      on_circle_and_axis(axis, at);
    }
  for (double x : {box.lo(0), box.hi(0)})
    for (double y : {box.lo(1), box.hi(1)}) points.emplace_back(x, y);
  if (a_c.norm() > 0.0) points.push_back(kb / a_c.norm() * a_c);
  if (s > 0.0) {  // the line meets the circle at its foot ± a chord's half length
    const Vec2 foot = b_f / (s * s) * a_f;
    const double d2 = kb * kb - foot.squaredNorm();
    if (d2 >= 0.0) {
      const Vec2 along = std::sqrt(d2) / s * Vec2(-a_f(1), a_f(0));
      points.push_back(foot + along);
      points.push_back(foot - along);
    }
  }
  // Rounding may put a point just outside: pull each into the box and slightly to the admitted side.
  std::vector<Vec2> out;
  for (Vec2 v : points) {
    if (!v.allFinite()) continue;
    if (s > 0.0) v -= 1e-12 * (1.0 + std::abs(b_f)) / (s * s) * a_f;
    v = box.clip(v);
    const double norm = v.norm();
    if (norm > kb) v *= kb * (1.0 - 1e-12) / norm;
    out.push_back(v);
  }
  return out;
}

double attained_violation(const verify::Claim& claim, ClaimSymmetry symmetry, const double* y) {
  const double none = -std::numeric_limits<double>::infinity();
  const int n = verify::claim_dimension(claim.id) - 2;
  const VelocityBox box{
      Vec2(claim.variables[static_cast<std::size_t>(n)].lo, claim.variables[static_cast<std::size_t>(n + 1)].lo),
      Vec2(claim.variables[static_cast<std::size_t>(n)].hi, claim.variables[static_cast<std::size_t>(n + 1)].hi)};
  const auto ki = claim.constants.cast<Interval>();
  RoundingGuard guard;
  std::array<Interval, 8> x{};
  for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = Interval(y[i]);
  // The relaxation's hypotheses (they do not depend on λ) certainly hold at y ...
  verify::ClaimValues<Interval> relaxed = dual_claim(claim.id, claim.options, ki, box, 0.0, x.data());
  add_symmetry_hypothesis(relaxed, symmetry, x.data());
  auto all_hold = [](const verify::ClaimValues<Interval>& v) {
    for (int i = 0; i < v.num_hypotheses; ++i) {
      const auto& h = v.hypotheses[static_cast<std::size_t>(i)];
      if (!h.by_construction && !((h.lhs - h.rhs).hi() <= 0.0)) return false;
    }
    return true;
  };
  if (!all_hold(relaxed)) return none;
  // ... and the claim's own at (y, v), v a candidate vertex of V ∩ {a_Fᵀv ≤ b_F} (the best a_cᵀv among them).
  const verify::ClaimInInput<double> s = claim_in_input(claim.id, claim.constants, y);
  double best = none;
  for (const Vec2& v :
       velocity_vertices(s.admitted.a, s.admitted.b, box, claim.constants.speed_bound, s.conclusion.a)) {
    x[static_cast<std::size_t>(n)] = Interval(v(0));
    x[static_cast<std::size_t>(n + 1)] = Interval(v(1));
    const verify::ClaimValues<Interval> full = verify::evaluate_claim(claim.id, ki, claim.options, x.data());
    if (all_hold(full)) best = std::max(best, (full.conclusion.lhs - full.conclusion.rhs).lo());
  }
  return best;
}

double dual_multiplier(const Vec2& a_c, const Vec2& a_f, double b_f, const VelocityBox& box, double kb) {
  auto phi = [&](double lam) {
    const Vec2 q = a_c - lam * a_f;
    return lam * b_f + std::min(box_support<double>(q, box), kb * q.norm());
  };
  const double scale = a_f.norm();
  if (!(scale > 0.0) || !std::isfinite(scale)) return 0.0;
  const double lam_max = 4.0 * (a_c.norm() + 1.0) / scale;
  // φ is the smaller of two convex functions of λ: the box piece λ b_F + σ_box(a_c − λ a_F), piecewise linear with
  // its minimum at 0, λ_max or a breakpoint a_c,i / a_F,i, and the ball piece, minimized in closed form. The
  // candidates are those points.
  std::array<double, 5> candidates{0.0, 0.0, 0.0, 0.0, 0.0};
  int nc = 1;
  for (int i = 0; i < 2; ++i)
    if (a_f(i) != 0.0 && a_c(i) / a_f(i) > 0.0) candidates[static_cast<std::size_t>(nc++)] = a_c(i) / a_f(i);
  candidates[static_cast<std::size_t>(nc++)] = lam_max;
  candidates[static_cast<std::size_t>(nc++)] = ball_minimum(a_c, a_f, b_f, kb, lam_max);
  double best = 0.0, best_value = phi(0.0);
  for (int i = 1; i < nc; ++i) {
    const double l = candidates[static_cast<std::size_t>(i)];
    const double v = phi(l);
    if (std::isfinite(v) && v < best_value) {
      best_value = v;
      best = l;
    }
  }
  return best;
}

ProverResult prove_by_duality(const verify::Claim& claim, const ProverOptions& opt, ClaimSymmetry symmetry) {
  if (!is_linear_in_input(claim.id))
    throw std::invalid_argument("certify::prove_by_duality: not a family claim: " +
                                std::string(verify::claim_name(claim.id)));
  const int n = verify::claim_dimension(claim.id) - 2;
  const VelocityBox box{
      Vec2(claim.variables[static_cast<std::size_t>(n)].lo, claim.variables[static_cast<std::size_t>(n + 1)].lo),
      Vec2(claim.variables[static_cast<std::size_t>(n)].hi, claim.variables[static_cast<std::size_t>(n + 1)].hi)};
  BoxProblem problem;
  for (int i = 0; i < n; ++i) {
    problem.lo.push_back(claim.variables[static_cast<std::size_t>(i)].lo);
    problem.hi.push_back(claim.variables[static_cast<std::size_t>(i)].hi);
  }
  // Split the longest side in metres: every coordinate is a length except the circle chart c, whose
  // point moves at most 4R per unit of c (|dp/dc| = 4R/(1 + t²), verify::circle_point).
  problem.split_scale.assign(static_cast<std::size_t>(n), 1.0);
  if (verify::claim_form(claim.id) == verify::ClaimForm::boundary) {
    problem.cuts_of_first = {-1.0, 1.0};
    problem.split_scale[0] = 4.0 * claim.constants.condition.R;
  }
  problem.can_falsify = false;
  const auto kd = claim.constants;
  const auto ki = claim.constants.cast<Interval>();
  const auto kg = claim.constants.cast<detail::IntervalDual>();
  // λ from the box's midpoint, so that the natural and the centred evaluations of a box (and the centred
  // form's value at the midpoint) use the same λ: the mean-value form needs f(m) and ∇f(X) of one
  // function. The last midpoint's λ is kept (this problem's own cache: one search runs on one thread).
  struct LambdaCache {
    std::array<double, 6> mid{};
    double lambda = 0.0;
    bool valid = false;
  };
  auto cache = std::make_shared<LambdaCache>();
  auto lambda_at = [&claim, kd, box, n, cache](auto const* y) {
    std::array<double, 6> m{};
    for (int i = 0; i < n; ++i) m[static_cast<std::size_t>(i)] = mid_of(y[i]);
    if (cache->valid && cache->mid == m) return cache->lambda;
    const verify::ClaimInInput<double> s = claim_in_input(claim.id, kd, m.data());
    cache->mid = m;
    cache->lambda = dual_multiplier(s.conclusion.a, s.admitted.a, s.admitted.b, box, kd.speed_bound);
    cache->valid = true;
    return cache->lambda;
  };
  problem.evaluate = [&claim, ki, box, lambda_at, symmetry](const Interval* y) {
    verify::ClaimValues<Interval> v = dual_claim(claim.id, claim.options, ki, box, lambda_at(y), y);
    add_symmetry_hypothesis(v, symmetry, y);
    return v;
  };
  problem.evaluate_gradient = [&claim, kg, box, lambda_at, symmetry](const detail::IntervalDual* y) {
    verify::ClaimValues<detail::IntervalDual> v = dual_claim(claim.id, claim.options, kg, box, lambda_at(y), y);
    add_symmetry_hypothesis(v, symmetry, y);
    return v;
  };
  problem.multiplier = [cache] { return cache->lambda; };
  problem.attained_violation = [&claim, symmetry](const double* y) { return attained_violation(claim, symmetry, y); };
  problem.confirm = [](std::span<const double>, std::optional<verify::ExactEvaluation>&) { return false; };
  return prove(problem, opt);
}

}  // namespace relsafe::certify
