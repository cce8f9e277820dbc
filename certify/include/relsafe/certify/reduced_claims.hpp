#pragma once
/// @file reduced_claims.hpp
/// The claims the prover decides in place of verify's, as templated functions of their coordinates
/// (header-only, over the core's formulas and verify's claim functions, no analysis library): the
/// family claims with v eliminated by duality (lagrangian.hpp) and the QP-feasibility claims
/// (feasibility.hpp). The prover evaluates them in intervals, the proof checker in exact rationals.
#include "relsafe/core/safety_filter.hpp"
#include "relsafe/verify/claim_functions.hpp"

namespace relsafe::certify {

/// φ(p̂) = b(p̂) − min_{v ∈ U_ad} a(p̂)ᵀv = b(p̂) + σ(−a(p̂)) for the family's half-plane: the core's one
/// definition of the QP's feasibility (halfplane_feasibility_margin, safety_filter.hpp).
template <class T>
T qp_feasibility_margin(Family family, const Vec2T<T>& p_hat, const ConditionParams<T>& c, const VelocityBox& box) {
  return halfplane_feasibility_margin(family_halfplane(family, p_hat, c), box);
}

/// A family claim's position part at coordinates y (boundary: [c, e_x, e_y]; everywhere: [p̂, e]).
template <class T>
verify::ClaimInInput<T> claim_in_input(verify::ClaimId id, const verify::ClaimConstants<T>& k, const T* y) {
  const Family f = verify::claim_family(id);
  return verify::claim_form(id) == verify::ClaimForm::boundary ? verify::boundary_claim_in_input(f, k, y)
                                                               : verify::everywhere_claim_in_input(f, k, y);
}

/// The family claim with v eliminated by weak duality (lagrangian.hpp) at position coordinates y: the
/// claim's hypotheses that do not involve v, F's QP feasible at p̂, and the dual conclusion
/// λ b_F + min(σ_box, k_b‖·‖)(a_c − λ a_F) ≤ b_c for the multiplier λ ≥ 0.
template <class T>
verify::ClaimValues<T> dual_claim(verify::ClaimId id, const verify::ClaimOptions& options,
                                  const verify::ClaimConstants<T>& k, const VelocityBox& box, double lambda,
                                  const T* y) {
  verify::ClaimValues<T> out;
  const verify::ClaimInInput<T> s = claim_in_input(id, k, y);
  if (verify::claim_form(id) == verify::ClaimForm::boundary) verify::add_boundary_position_hypotheses(out, k, s);
  else verify::add_everywhere_position_hypotheses(out, k, options, s);
  // Implied by "v in U_ad and F admits v": the family's QP is feasible at p̂ (feasibility.hpp). Stated so
  // that estimates where F admits no admissible v are discharged as vacuous without any λ.
  out.hypothesis("0 <= b_F(p_hat) - min_{v in U_ad} a_F(p_hat)^T v (F admits some v)", T(0),
                 qp_feasibility_margin(verify::claim_family(id), s.p_hat, k.condition, box));
  const T lam(lambda);
  const Vec2T<T> q(T(s.conclusion.a(0) - lam * s.admitted.a(0)), T(s.conclusion.a(1) - lam * s.admitted.a(1)));
  const T by_box = box_support(q, box);
  const T by_ball = k.speed_bound * scalar_sqrt(verify::squared_norm(q));
  const T sigma = -scalar_max(T(-by_box), T(-by_ball));
  out.conclusion = {"lambda b_F + sigma_V(a_c - lambda a_F) <= b_c (v eliminated by duality)", false,
                    T(lam * s.admitted.b + sigma), s.conclusion.b};
  return out;
}

/// `qp.feasible.<family>` at x = [p̂_x, p̂_y]: r_min ≤ ‖p̂‖ ≤ ρ_max ⇒ φ(p̂) ≥ 0 (r_min = 2R, or a
/// neighbour's distance d for joint_feasibility.hpp).
template <class T>
verify::ClaimValues<T> feasibility_claim(Family family, const ConditionParams<T>& c, const VelocityBox& box,
                                         const T& rho_max, const T& r_min, bool r_min_is_2R, const T* x) {
  verify::ClaimValues<T> out;
  const Vec2T<T> p_hat(x[0], x[1]);
  out.hypothesis(r_min_is_2R ? "4R^2 <= |p_hat|^2 (estimate outside the collision disc)"
                             : "d^2 <= |p_hat|^2 (neighbour at distance >= d)",
                 r_min * r_min, verify::squared_norm(p_hat));
  out.hypothesis("|p_hat|^2 <= rho_max^2 (estimate in D)", verify::squared_norm(p_hat), rho_max * rho_max);
  out.conclusion = {"0 <= b(p_hat) - min_{v in U_ad} a(p_hat)^T v (the QP is feasible)", false, T(0),
                    qp_feasibility_margin(family, p_hat, c, box)};
  out.quantity(p_hat);
  return out;
}

}  // namespace relsafe::certify
