#pragma once
/// @file generators.hpp
/// RapidCheck generators and checkers for property tests of safety filters — yours or ours — against
/// relsafe's claims (docs/claims.md). Header-only; include <rapidcheck.h> and link relsafe::verify.
///
/// Builds on the core generators (relsafe/testing/generators.hpp: real_in, position_in_disk,
/// velocity_box, ...) and adds what a claim ranges over: parameter sets that pass the loader's
/// validation, truths on the boundary of C, estimates inside an error ball, admissible inputs
/// (U_ad and ‖v‖ ≤ k_b, Assumption 1), inputs a family admits, and whole claim instances satisfying
/// a claim's hypotheses. A typical property of your own filter `my_filter(p_hat) -> v`:
///
///   rc::prop("my filter keeps the boundary condition (4.19)", [] {
///     using namespace relsafe::verify::testing;
///     const relsafe::ParameterSet ps = *parameter_set();
///     const relsafe::verify::Claim claim = relsafe::verify::make_claim(relsafe::verify::ClaimId::prop2_boundary, ps);
///     const relsafe::Vec2 p = *truth_on_boundary(ps.R);
///     const relsafe::Vec2 e = *error_in_ball(ps.gamma[0]);
///     const relsafe::Vec2 v = my_filter(p - e);
///     const ClaimCheck c = check_claim(claim, boundary_coordinates(p, e, v));
///     RC_PRE(c.hypotheses_hold);          // my_filter's v must be admissible and admitted
///     RC_ASSERT(c.conclusion_holds);      // p^T v <= 0
///   });
#include <rapidcheck.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <ostream>
#include <vector>

#include "relsafe/sim/params.hpp"
#include "relsafe/testing/generators.hpp"
#include "relsafe/verify/claims.hpp"
#include "relsafe/verify/exact.hpp"

namespace relsafe::verify::testing {

/// A parameter set that load_parameter_set would accept: R ∈ [0.1, 1], α ∈ [0.1, 3], w_1 ∈ [0.05, 0.95]
/// (w_2 = 1 − w_1), γ_i ∈ [0.01, 1], k_b ∈ [0.1, 2], η ∈ [0.05, 0.95], M ∈ [0, 0.5], Ṁ ∈ [−0.5, 0.5],
/// Jensen-consistent moments, a box with lo < 0 < hi, ρ_max ∈ [2R + 1, 10] and γ_h = 2ρ_max (the
/// loader's default, the tightest linear Lipschitz constant on D).
inline rc::Gen<ParameterSet> parameter_set() {
  return rc::gen::exec([]() {
    ParameterSet ps;
    ps.name = "generated";
    ps.source = "relsafe::verify::testing::parameter_set()";
    ps.R = *relsafe::testing::real_in(0.1, 1.0);
    ps.alpha = *relsafe::testing::real_in(0.1, 3.0);
    const double w1 = *relsafe::testing::real_in(0.05, 0.95);
    ps.w = {w1, 1.0 - w1};
    ps.gamma = {*relsafe::testing::real_in(0.01, 1.0), *relsafe::testing::real_in(0.01, 1.0)};
    ps.kb = *relsafe::testing::real_in(0.1, 2.0);
    ps.eta = *relsafe::testing::real_in(0.05, 0.95);
    ps.iss_M = *relsafe::testing::real_in(0.0, 0.5);
    ps.iss_Mdot = *relsafe::testing::real_in(-0.5, 0.5);
    ps.m1 = *relsafe::testing::real_in(0.001, 0.5);
    ps.m2 = ps.m1 * ps.m1 * (*relsafe::testing::real_in(1.0, 4.0));
    ps.limits.v = *relsafe::testing::velocity_box(1.5);
    ps.rho_max = *relsafe::testing::real_in(2.0 * ps.R + 1.0, 10.0);
    ps.gamma_h = 2.0 * ps.rho_max;
    ps.activation_range = 2.0 * ps.R + *relsafe::testing::real_in(0.0, 2.0);
    ps.tags1 = ps.tags2 = relsafe::testing::thesis_tag_layout().self;
    return ps;
  });
}

/// Error e with ‖e‖ < radius, uniform by area (radius 0: e = 0).
inline rc::Gen<Vec2> error_in_ball(double radius) {
  if (!(radius > 0.0)) return rc::gen::just(Vec2(Vec2::Zero()));
  return relsafe::testing::position_in_disk(radius);
}

/// Estimate p̂ = p − e with ‖e‖ < radius (e = p − p̂, §4.3).
inline rc::Gen<Vec2> estimate_in_error_ball(const Vec2& p, double radius) {
  return rc::gen::map(error_in_ball(radius), [p](const Vec2& e) { return Vec2(p - e); });
}

/// Truth on the boundary of C: ‖p‖ = 2R, uniform in angle.
inline rc::Gen<Vec2> truth_on_boundary(double R) {
  return rc::gen::map(relsafe::testing::heading(),
                      [R](double th) { return Vec2(2.0 * R * std::cos(th), 2.0 * R * std::sin(th)); });
}

/// Admissible input of Assumption 1: v ∈ U_ad and ‖v‖ ≤ k_b. Uniform on the box ∩ disk (by drawing
/// in the box clipped to [−k_b, k_b]² and pulling points outside the disk onto a random radius inside).
inline rc::Gen<Vec2> admissible_input(const VelocityBox& box, double kb) {
  return rc::gen::exec([box, kb]() {
    const Vec2 lo = box.lo.cwiseMax(Vec2::Constant(-kb)), hi = box.hi.cwiseMin(Vec2::Constant(kb));
    Vec2 v(*relsafe::testing::real_in(lo(0), hi(0)), *relsafe::testing::real_in(lo(1), hi(1)));
    if (v.norm() > kb) v *= kb / v.norm() * (*relsafe::testing::real_in(0.0, 1.0));
    return v;
  });
}

/// The admissible input minimizing aᵀv over U_ad ∩ {‖v‖ ≤ k_b}: an extreme point of that convex set,
/// i.e. −k_b a/‖a‖ if it lies in the box, a box corner inside the disk, or a box edge meeting the circle.
inline std::optional<Vec2> most_admissible_input(const Vec2& a, const VelocityBox& box, double kb) {
  std::vector<Vec2> candidates;
  auto in_box = [&](const Vec2& v) {
    return (v.array() >= box.lo.array()).all() && (v.array() <= box.hi.array()).all();
  };
  if (a.norm() > 0.0) candidates.push_back(-kb * a / a.norm());
  for (double x : {box.lo(0), box.hi(0)})
    for (double y : {box.lo(1), box.hi(1)}) candidates.emplace_back(x, y);
  for (int axis = 0; axis < 2; ++axis)
    for (double c : {box.lo(axis), box.hi(axis)})
      if (std::abs(c) <= kb)
        for (double s : {-1.0, 1.0}) {
          Vec2 v;
          v(axis) = c;
          v(1 - axis) = s * std::sqrt(kb * kb - c * c);
          candidates.push_back(v);
        }
  std::optional<Vec2> best;
  for (const Vec2& v : candidates)
    if (in_box(v) && v.norm() <= kb * (1.0 + 1e-15) && (!best || a.dot(v) < a.dot(*best))) best = v;
  return best;
}

/// An admissible input the half-plane admits (aᵀv ≤ b), or nullopt when none exists: on the segment
/// from a random admissible input towards the most admissible one, at a random admitted point.
inline rc::Gen<std::optional<Vec2>> admitted_input(const HalfPlane<double>& hp, const VelocityBox& box, double kb) {
  return rc::gen::exec([hp, box, kb]() -> std::optional<Vec2> {
    const std::optional<Vec2> v_min = most_admissible_input(hp.a, box, kb);
    if (!v_min || hp.a.dot(*v_min) > hp.b) return std::nullopt;
    const Vec2 v0 = *admissible_input(box, kb);
    const double g0 = hp.a.dot(v0), gmin = hp.a.dot(*v_min);
    const double lam_max = g0 <= hp.b ? 1.0 : (hp.b - gmin) / (g0 - gmin);  // aᵀ(v_min + λ(v0 − v_min)) ≤ b
    const double lam = lam_max * (*relsafe::testing::real_in(0.0, 1.0));
    return Vec2(*v_min + lam * (v0 - *v_min));
  });
}

/// Coordinates of the boundary form for a truth p (‖p‖ = 2R, up to rounding), error e and input v:
/// [c, e, v] with c the circle chart coordinate of p (inverse of circle_point).
inline std::vector<double> boundary_coordinates(const Vec2& p, const Vec2& e, const Vec2& v) {
  const double r = p.norm();
  double c;
  if (p(0) >= 0.0) {
    c = p(1) / (r + p(0));  // t = tan(θ/2), |t| ≤ 1
  } else {
    const double t = p(1) / (r - p(0));  // the mirrored point (−x, y) has t = y/(r + (−x))
    c = t >= 0.0 ? 2.0 - t : -2.0 - t;
  }
  return {c, e(0), e(1), v(0), v(1)};
}
/// Coordinates of the everywhere form: [p̂, e, v].
inline std::vector<double> everywhere_coordinates(const Vec2& p_hat, const Vec2& e, const Vec2& v) {
  return {p_hat(0), p_hat(1), e(0), e(1), v(0), v(1)};
}

/// Hypotheses and conclusion of a claim at x, in double (relative tolerance `tol` on each side) or exactly.
struct ClaimCheck {
  bool hypotheses_hold = false;
  bool conclusion_holds = false;
  double violation = 0.0;
};
inline ClaimCheck check_claim(const Claim& claim, const std::vector<double>& x, double tol = 1e-12) {
  ClaimCheck c;
  const ClaimValues<double> v = evaluate(claim, x);
  c.hypotheses_hold = true;
  for (std::size_t i = 0; i < claim.variables.size(); ++i)
    c.hypotheses_hold = c.hypotheses_hold && x[i] >= claim.variables[i].lo && x[i] <= claim.variables[i].hi;
  for (int i = 0; i < v.num_hypotheses; ++i) {
    const auto& s = v.hypotheses[static_cast<std::size_t>(i)];
    const double slack = tol * (1.0 + std::abs(s.lhs) + std::abs(s.rhs));
    c.hypotheses_hold =
        c.hypotheses_hold && (s.by_construction ? std::abs(s.lhs - s.rhs) <= slack : s.lhs <= s.rhs + slack);
  }
  c.violation = v.violation();
  c.conclusion_holds =
      v.conclusion.lhs <= v.conclusion.rhs + tol * (1.0 + std::abs(v.conclusion.lhs) + std::abs(v.conclusion.rhs));
  return c;
}
inline ClaimCheck check_claim_exactly(const Claim& claim, const std::vector<double>& x) {
  const ExactEvaluation ev = evaluate_exactly(claim, x);
  return {ev.hypotheses_hold, !ev.violated, ev.violation};
}

/// Inside a RapidCheck property: the claim's margin in double agrees with the exact re-check at x (to `rel`
/// relative to the sides' size), and so does its sign wherever the double margin is clear of 0. Returns the
/// double evaluation for further checks.
inline ClaimValues<double> rc_assert_double_agrees_with_exact(const Claim& claim, const std::vector<double>& x,
                                                              double rel = 1e-9) {
  ClaimValues<double> v = evaluate(claim, x);
  const ExactEvaluation ev = evaluate_exactly(claim, x);
  const double scale = 1.0 + std::abs(v.conclusion.lhs) + std::abs(v.conclusion.rhs);
  RC_ASSERT(std::abs(v.violation() - ev.violation) <= rel * scale);
  if (std::abs(v.violation()) > rel * scale) RC_ASSERT(ev.violated == (v.violation() > 0.0));
  return v;
}

/// Coordinates of a pointwise claim whose hypotheses hold in double: the truth/estimate pair from the
/// error ball, the input admitted by the claim's family at the estimate. Discards (rc::gen::suchThat)
/// the draws where the hypotheses cannot be met (e.g. no admissible input is admitted).
inline rc::Gen<std::vector<double>> claim_instance(const Claim& claim) {
  auto draw = [claim]() -> std::vector<double> {
    const ClaimConstants<double>& k = claim.constants;
    const double rho = k.rho_max;
    VelocityBox box;
    box.lo = Vec2(claim.variables.size() > 4 ? claim.variables[claim.variables.size() - 2].lo : 0.0,
                  claim.variables.size() > 4 ? claim.variables.back().lo : 0.0);
    box.hi = Vec2(claim.variables.size() > 4 ? claim.variables[claim.variables.size() - 2].hi : 0.0,
                  claim.variables.size() > 4 ? claim.variables.back().hi : 0.0);
    switch (claim_form(claim.id)) {
      case ClaimForm::boundary:
      case ClaimForm::everywhere: {
        const bool boundary = claim_form(claim.id) == ClaimForm::boundary;
        const Vec2 p = boundary ? *truth_on_boundary(k.condition.R) : *relsafe::testing::position_in_disk(rho);
        const Vec2 e = *error_in_ball(k.error_radius);
        const Vec2 p_hat = p - e;
        const HalfPlane<double> hp = claim_family_halfplane(claim_family(claim.id), p_hat, k.condition);
        const std::optional<Vec2> v = *admitted_input(hp, box, k.speed_bound);
        if (!v) return {};
        return boundary ? boundary_coordinates(p, e, *v) : everywhere_coordinates(p_hat, e, *v);
      }
      case ClaimForm::decrease: {
        const Vec2 p_hat = *relsafe::testing::position_in_disk(rho);
        ConditionParams<double> c2 = k.condition;
        c2.w = 1.0 - k.condition.w;
        const Family f = claim_family(claim.id);
        const std::optional<Vec2> v1 = *admitted_input(family_halfplane(f, p_hat, k.condition), box, k.speed_bound);
        const std::optional<Vec2> v2 = *admitted_input(family_halfplane(f, Vec2(-p_hat), c2), box, k.speed_bound);
        if (!v1 || !v2) return {};
        return {p_hat(0), p_hat(1), (*v1)(0), (*v1)(1), (*v2)(0), (*v2)(1)};
      }
      case ClaimForm::sampled: {  // [p̂, e, v, τ]: the input box is coordinates 4 and 5
        const VelocityBox vbox{Vec2(claim.variables[4].lo, claim.variables[5].lo),
                               Vec2(claim.variables[4].hi, claim.variables[5].hi)};
        const Vec2 p_hat = *relsafe::testing::position_in_disk(rho);
        const Vec2 e = *error_in_ball(k.error_radius);
        const HalfPlane<double> hp = family_halfplane(claim_family(claim.id), p_hat, k.condition);
        const std::optional<Vec2> v = *admitted_input(hp, vbox, k.speed_bound);
        if (!v) return {};
        const double tau = *relsafe::testing::real_in(0.0, claim.variables[6].hi);
        return {p_hat(0), p_hat(1), e(0), e(1), (*v)(0), (*v)(1), tau};
      }
      case ClaimForm::inclusion: {
        const Vec2 p_hat = *relsafe::testing::position_in_disk(rho);
        const Vec2 e = *error_in_ball(k.condition.M);
        return {p_hat(0), p_hat(1), e(0), e(1)};
      }
      case ClaimForm::lipschitz_linear:
      case ClaimForm::lipschitz_squared: {
        const Vec2 p = *relsafe::testing::position_in_disk(rho);
        const Vec2 q = *relsafe::testing::position_in_disk(rho);
        return {p(0), p(1), q(0), q(1)};
      }
      case ClaimForm::activation: {  // [ρ, δ, u, τ]: filters inactive (ρ + δ ≥ r_act), ‖u‖ ≤ 2s
        const double eps = k.error_radius;
        const double rho_lo = std::clamp(k.activation_range - eps, 0.0, rho);
        const double r = *relsafe::testing::real_in(rho_lo, rho);
        const double delta = *relsafe::testing::real_in(std::clamp(k.activation_range - r, -eps, eps), eps);
        const Vec2 u = *relsafe::testing::position_in_disk(2.0 * k.speed_bound);
        const double tau = *relsafe::testing::real_in(0.0, claim.variables[4].hi);
        return {r, delta, u(0), u(1), tau};
      }
      case ClaimForm::markov: break;
    }
    return {};
  };
  return rc::gen::suchThat(rc::gen::exec(draw), [claim](const std::vector<double>& x) {
    return !x.empty() && check_claim(claim, x, 0.0).hypotheses_hold;
  });
}

}  // namespace relsafe::verify::testing

namespace relsafe {
/// How RapidCheck prints a generated parameter set in a counterexample (found by argument-dependent lookup).
inline void showValue(const ParameterSet& ps, std::ostream& os) {
  os << "ParameterSet{R=" << ps.R << ", alpha=" << ps.alpha << ", w=(" << ps.w[0] << ", " << ps.w[1] << "), gamma=("
     << ps.gamma[0] << ", " << ps.gamma[1] << "), kb=" << ps.kb << ", v box=[" << ps.limits.v.lo(0) << ", "
     << ps.limits.v.hi(0) << "] x [" << ps.limits.v.lo(1) << ", " << ps.limits.v.hi(1) << "], M=" << ps.iss_M
     << ", Mdot=" << ps.iss_Mdot << ", m1=" << ps.m1 << ", m2=" << ps.m2 << ", rho_max=" << ps.rho_max << "}";
}
}  // namespace relsafe
