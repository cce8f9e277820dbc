#pragma once
/// @file claim_functions.hpp
/// The pointwise claims of DESIGN.md ("Claims the analysis layer must be able to decide"), each one
/// templated function of the claim's coordinates x that returns both sides of every hypothesis and
/// of the conclusion. A claim holds at x when every hypothesis holds and the conclusion does:
///
///   claim(x) ⇔ [∀i: hypotheses[i].lhs ≤ hypotheses[i].rhs] ⇒ conclusion.lhs ≤ conclusion.rhs,
///   violation(x) = conclusion.lhs − conclusion.rhs  (> 0 at a counterexample).
///
/// The functions only combine the core's templated formulas (barrier_h, the families' half-planes
/// of conditions.hpp): there is no second copy of any formula. They are instantiated for double
/// (falsifier), for forward-mode dual numbers (exact derivatives for SLSQP and Ipopt), for CGAL's
/// exact rationals and CORE::Expr (the witness re-check, exact.cpp) and can be instantiated for a
/// sound interval type (the certify layer). `T` needs +, −, ×, ÷, the comparisons and
/// relsafe::ScalarOps<T> (sqrt, max); comparisons only appear in the circle chart and in `max`.
#include <array>
#include <optional>
#include <string_view>

#include "relsafe/core/conditions.hpp"

namespace relsafe::verify {

/// The claim ids of DESIGN.md. Stable: reports, JSON and tests use their names (claim_name()).
enum class ClaimId {
  lipschitz_linear,   ///< |h(p) − h(q)| ≤ γ_h‖p − q‖ on D (§2.4.1)
  lipschitz_squared,  ///< |h(p) − h(p̂)| ≤ γ_h‖p − p̂‖² on D (as used for (4.10)–(4.11))
  thm5_inclusion,     ///< p̂ ∈ Ĉ (4.11) and ‖e‖ ≤ M ⇒ p ∈ C (4.2)
  cor1_boundary,
  cor1_everywhere,
  prop1_boundary,
  prop1_everywhere,
  prop2_boundary,
  prop2_everywhere,
  thm5_boundary,
  thm5_everywhere,
  thm6_boundary,
  thm6_everywhere,
  thm6_markov,            ///< Theorem 6's Markov step; a statement about distributions (markov.hpp), not pointwise
  thm5_decrease,          ///< (4.12) and (4.13) ⇒ Ḣ ≥ −2αH, the derivative step of Theorem 5's proof
  thm5_decay_boundary,    ///< the boundary form for the condition Theorem 5's proof needs
  thm5_decay_everywhere,  ///< the everywhere form for it
  thm5_decay_decrease,    ///< the derivative step for it
  cor1_sampled,  ///< inputs held over [t, t + T_s] from estimates keep h(p(τ)) ≥ 0 (docs/theory.md, "Safety between samples")
  prop1_sampled,
  prop2_sampled,
  thm5_sampled,
  thm6_sampled,
  activation_range,        ///< inactive filters over one T_s from the activation range cannot bring the robots to 2R
  centralized_boundary,    ///< Theorem 4's condition (4.3) at the estimate, boundary form
  centralized_everywhere,  ///< Theorem 4's condition (4.3) at the estimate ⇒ (4.3) at the truth
};

/// Shape of a claim's hypotheses and conclusion.
enum class ClaimForm {
  lipschitz_linear,
  lipschitz_squared,
  inclusion,   ///< thm5.inclusion
  boundary,    ///< ‖p‖ = 2R, F admits v at p̂ ⇒ pᵀv ≤ 0 (4.19)
  everywhere,  ///< F admits v at p̂ ⇒ pᵀv ≤ wα(‖p‖² − 4R²) (4.5)
  markov,
  decrease,  ///< both robots' F admit their inputs ⇒ Ḣ ≥ −2αH (H of (4.10)), the step of Theorem 5's proof
  sampled,   ///< p ∈ C, both robots' F admit their inputs at the sample, held over τ ∈ [0, T_s] ⇒ h(p(τ)) ≥ 0
  activation,  ///< measured range ≥ r_act, any admissible inputs held over τ ∈ [0, T_s] ⇒ h(p(τ)) ≥ 0
};

/// Everything a claim's formulas depend on, in the scalar type T. The conditions are evaluated with
/// `condition`; the sets the variables range over use the other fields. They normally agree (γ of
/// the condition is the error radius, k_b of the condition is the speed bound); a planted false claim
/// in a test makes them differ (e.g. a condition with k_b = 0 drops the γk_b term, one with γ/2
/// shrinks the margin) without any second copy of a formula.
template <class T>
struct ClaimConstants {
  ConditionParams<T> condition;  ///< the robot's constants fed to the half-plane and to h
  T error_radius;                ///< ‖e‖ ≤ error_radius: γ (Assumption 1; thm6 deterministic forms), M for thm5;
                                 ///< activation.range: the worst range error ε
  T speed_bound;                 ///< ‖v‖ ≤ k_b (Assumption 1); activation.range: the largest admissible speed s
  T rho_max;                     ///< the domain D = {‖p‖ ≤ rho_max} for the truth and the estimate
  /// Everywhere form only: 0 for its conclusion (4.5); T_s > 0 replaces it by the robot's share of the
  /// inter-sample budget, 2T_s pᵀv ≤ w h(p) (the share lemma of the `<family>.sampled` proof, docs/theory.md).
  double share_hold_time = 0.0;
  /// activation.range only: the measured range r_act below which the filters act (safety.activation_range).
  double activation_range = 0.0;

  template <class U>
  ClaimConstants<U> cast() const {
    return {
        condition.template cast<U>(), U(error_radius), U(speed_bound), U(rho_max), share_hold_time, activation_range};
  }
};

/// Variants of a claim used by the tools (never by the claim ids themselves).
struct ClaimOptions {
  /// Everywhere form only: adds the hypothesis p ∈ C (h(p) ≥ 0), so that a counterexample starts
  /// out of collision and can be replayed. A counterexample of the restricted claim is one of the claim.
  bool truth_in_safe_set = false;
};

/// lhs ≤ rhs (or lhs = rhs for a hypothesis that holds by construction of the coordinates).
template <class T>
struct Sides {
  const char* name = "";
  bool by_construction = false;  ///< an equality the coordinates satisfy identically (e.g. ‖p‖ = 2R)
  T lhs{};
  T rhs{};
  bool involves_input = false;  ///< depends on the velocity v (family claims; see ClaimInInput)
};

template <class T>
struct ClaimValues {
  static constexpr int kMaxHypotheses = 8;
  static constexpr int kMaxQuantities = 4;
  std::array<Sides<T>, kMaxHypotheses> hypotheses{};
  int num_hypotheses = 0;
  Sides<T> conclusion{};
  std::array<Vec2T<T>, kMaxQuantities> quantities{};  ///< named points of the instance (claim's quantity_names)
  int num_quantities = 0;

  void hypothesis(const char* name, const T& lhs, const T& rhs, bool by_construction = false,
                  bool involves_input = false) {
    hypotheses[static_cast<std::size_t>(num_hypotheses++)] = {name, by_construction, lhs, rhs, involves_input};
  }
  void quantity(const Vec2T<T>& q) { quantities[static_cast<std::size_t>(num_quantities++)] = q; }
  /// conclusion.lhs − conclusion.rhs: positive exactly where the conclusion fails.
  T violation() const { return conclusion.lhs - conclusion.rhs; }
};

template <class T>
T squared_norm(const Vec2T<T>& a) {
  return a(0) * a(0) + a(1) * a(1);
}
template <class T>
T dot(const Vec2T<T>& a, const Vec2T<T>& b) {
  return a(0) * b(0) + a(1) * b(1);
}

/// A point of the circle ‖p‖ = radius as a rational function of one chart coordinate c ∈ [−2, 2]:
/// for |c| ≤ 1, t = c and p = radius·((1 − t²)/(1 + t²), 2t/(1 + t²)) (the half x ≥ 0); for c > 1,
/// t = 2 − c and for c < −1, t = −2 − c, with x mirrored (the half x ≤ 0). The map is onto, C¹ and
/// periodic (c = ±2 give (−radius, 0)), and every rational c gives an exactly rational point on
/// the circle: the boundary hypothesis ‖p‖ = 2R then holds exactly in the re-check.
template <class T>
Vec2T<T> circle_point(const T& c, const T& radius) {
  T t = c;
  bool mirrored = false;
  if (c > T(1)) {
    t = T(2) - c;
    mirrored = true;
  } else if (c < T(-1)) {
    t = T(-2) - c;
    mirrored = true;
  }
  const T tt = t * t;
  const T x = radius * (T(1) - tt) / (T(1) + tt);
  const T y = radius * (T(2) * t) / (T(1) + tt);
  return Vec2T<T>(mirrored ? T(-x) : x, y);
}

/// The relative position of robot j in robot i's frame after both robots held their body-frame velocities
/// v_i, v_j (frames aligned, no rotation) for a time τ: p + τ(v_j − v_i) (3.4 with ω = 0).
template <class T>
Vec2T<T> held_input_relative_position(const Vec2T<T>& p, const Vec2T<T>& v_i, const Vec2T<T>& v_j, const T& tau) {
  return Vec2T<T>(p(0) + tau * (v_j(0) - v_i(0)), p(1) + tau * (v_j(1) - v_i(1)));
}

/// One robot's share of the inter-sample budget, as a half-plane in its held input v: 2T_s pᵀv ≤ w h(p).
/// Summed over both robots (w_1 + w_2 = 1) it gives h(p) + τḣ(0) ≥ 0 for τ ∈ [0, T_s] (ḣ(0) = −2(p₁₂ᵀv₁ +
/// p₂₁ᵀv₂)), hence h(p(τ)) = h(p) + τḣ(0) + τ²‖v₂ − v₁‖² ≥ 0 over the hold (docs/theory.md, "Safety between samples").
template <class T>
HalfPlane<T> sampled_share_halfplane(const Vec2T<T>& p, const T& hold_time, const ConditionParams<T>& c) {
  const T twice = T(2) * hold_time;
  return {Vec2T<T>(twice * p(0), twice * p(1)), T(c.w * barrier_h(p, c.R))};
}

/// Theorem 4's centralized condition (4.3), p₁₂ᵀv₁ + p₂₁ᵀv₂ ≤ α h(p₁₂) (core's centralized_halfplane), for the
/// mirrored pair — robot 2's frame aligned with robot 1's, p₂₁ = −p₁₂ and v₂ = −v₁ — as a half-plane in robot 1's
/// v: (p₁₂ + p₁₂)ᵀv ≤ αh. With aligned frames the condition depends on v₁ − v₂ only, and for U_ad ∩ {‖v‖ ≤ k_b}
/// symmetric about 0 (every bundled set) {v₁ − v₂} = {2v}: the mirrored pair then covers every pair of inputs.
template <class T>
HalfPlane<T> centralized_mirrored_halfplane(const Vec2T<T>& p12, const ConditionParams<T>& c) {
  const HalfPlane4<T> hp = centralized_halfplane(p12, Vec2T<T>(T(-p12(0)), T(-p12(1))), c.R, c.alpha);
  return {Vec2T<T>(T(hp.a(0) - hp.a(2)), T(hp.a(1) - hp.a(3))), hp.b};
}

/// The half-plane a family claim admits v with: the family's (conditions.hpp), or (4.3) for the mirrored pair.
template <class T>
HalfPlane<T> claim_family_halfplane(Family family, const Vec2T<T>& p_hat, const ConditionParams<T>& c) {
  return family == Family::centralized ? centralized_mirrored_halfplane(p_hat, c) : family_halfplane(family, p_hat, c);
}

/// The family claims are linear in the velocity v: for fixed coordinates of the position part, F admits v
/// at p̂ iff a_Fᵀv ≤ b_F (F's half-plane, conditions.hpp) and the conclusion is a_cᵀv ≤ b_c. This is that
/// structure, built once here and used by the claims below and by the prover, which eliminates v by
/// duality (certify/lagrangian.hpp).
template <class T>
struct ClaimInInput {
  Vec2T<T> p_hat, e, p;
  HalfPlane<T> admitted;    ///< F at the estimate p̂
  HalfPlane<T> conclusion;  ///< (4.19): pᵀv ≤ 0, or (4.5) at the truth: pᵀv ≤ wα(‖p‖² − 4R²)
};

/// Boundary form, position coordinates [c, e_x, e_y]: p = circle_point(c, 2R), p̂ = p − e.
template <class T>
ClaimInInput<T> boundary_claim_in_input(Family family, const ClaimConstants<T>& k, const T* x);
/// Everywhere form, position coordinates [p̂_x, p̂_y, e_x, e_y]: p = p̂ + e.
template <class T>
ClaimInInput<T> everywhere_claim_in_input(Family family, const ClaimConstants<T>& k, const T* x);

/// Boundary (Nagumo) form, coordinates x = [c, e_x, e_y, v_x, v_y]: p = circle_point(c, 2R) so
/// ‖p‖ = 2R, p̂ = p − e (e = p − p̂, §4.3), v ∈ U_ad by the coordinate bounds. Hypotheses: ‖e‖ ≤ r,
/// ‖v‖ ≤ k_b, ‖p̂‖ ≤ ρ_max, and F's half-plane admits v at p̂. Conclusion (4.19): pᵀv ≤ 0.
template <class T>
ClaimInInput<T> boundary_claim_in_input(Family family, const ClaimConstants<T>& k, const T* x) {
  ClaimInInput<T> s;
  s.p = circle_point(x[0], T(T(2) * k.condition.R));
  s.e = Vec2T<T>(x[1], x[2]);
  s.p_hat = s.p - s.e;
  s.admitted = claim_family_halfplane(family, s.p_hat, k.condition);
  s.conclusion = {s.p, T(0)};
  return s;
}

/// The boundary form's hypotheses that do not involve v: ‖p‖ = 2R (by construction), ‖e‖ ≤ r, ‖p̂‖ ≤ ρ_max.
template <class T>
void add_boundary_position_hypotheses(ClaimValues<T>& out, const ClaimConstants<T>& k, const ClaimInInput<T>& s) {
  const T two_R = T(2) * k.condition.R;
  out.hypothesis("|p|^2 = 4R^2 (p on the boundary of C)", squared_norm(s.p), two_R * two_R, true);
  out.hypothesis("|e|^2 <= r^2 (error bound: gamma, or M for thm5)", squared_norm(s.e),
                 k.error_radius * k.error_radius);
  out.hypothesis("|p_hat|^2 <= rho_max^2 (estimate in D)", squared_norm(s.p_hat), k.rho_max * k.rho_max);
}

/// The part of a family claim that involves v, the same for both forms: ‖v‖ ≤ k_b (Assumption 1), F
/// admits v at p̂, the conclusion a_cᵀv ≤ b_c; then the reported quantities p̂, e, p, v.
template <class T>
void add_input_hypotheses_and_conclusion(ClaimValues<T>& out, const ClaimConstants<T>& k, const ClaimInInput<T>& s,
                                         const Vec2T<T>& v, const char* conclusion) {
  out.hypothesis("|v|^2 <= kb^2 (Assumption 1)", squared_norm(v), k.speed_bound * k.speed_bound, false, true);
  out.hypothesis("F admits v at p_hat: a(p_hat)^T v <= b(p_hat)", dot(s.admitted.a, v), s.admitted.b, false, true);
  out.conclusion = {conclusion, false, dot(s.conclusion.a, v), s.conclusion.b, true};
  out.quantity(s.p_hat);
  out.quantity(s.e);
  out.quantity(s.p);
  out.quantity(v);
}

template <class T>
ClaimValues<T> evaluate_boundary_claim(Family family, const ClaimConstants<T>& k, const T* x) {
  ClaimValues<T> out;
  const ClaimInInput<T> s = boundary_claim_in_input(family, k, x);
  const Vec2T<T> v(x[3], x[4]);
  add_boundary_position_hypotheses(out, k, s);
  add_input_hypotheses_and_conclusion(out, k, s, v, "p^T v <= 0 (4.19)");
  return out;
}

/// Everywhere form, coordinates x = [p̂_x, p̂_y, e_x, e_y, v_x, v_y]: p = p̂ + e. Hypotheses: ‖e‖ ≤ r,
/// ‖v‖ ≤ k_b, ‖p̂‖, ‖p‖ ≤ ρ_max, F admits v at p̂ (and p ∈ C with truth_in_safe_set). Conclusion:
/// Corollary 1's condition (4.5) at the true position, pᵀv ≤ wα(‖p‖² − 4R²) — cor1_halfplane(p).
template <class T>
ClaimInInput<T> everywhere_claim_in_input(Family family, const ClaimConstants<T>& k, const T* x) {
  ClaimInInput<T> s;
  s.p_hat = Vec2T<T>(x[0], x[1]);
  s.e = Vec2T<T>(x[2], x[3]);
  s.p = s.p_hat + s.e;
  s.admitted = claim_family_halfplane(family, s.p_hat, k.condition);
  s.conclusion = cor1_halfplane(s.p, k.condition);  // Corollary 1's condition (4.5) at the true position
  if (family == Family::centralized)
    s.conclusion = centralized_mirrored_halfplane(s.p, k.condition);  // (4.3) at the truth
  if (k.share_hold_time > 0.0) s.conclusion = sampled_share_halfplane(s.p, T(k.share_hold_time), k.condition);
  return s;
}

/// The everywhere form's hypotheses that do not involve v: ‖e‖ ≤ r, ‖p̂‖, ‖p‖ ≤ ρ_max (and p ∈ C with
/// truth_in_safe_set).
template <class T>
void add_everywhere_position_hypotheses(ClaimValues<T>& out, const ClaimConstants<T>& k, const ClaimOptions& opt,
                                        const ClaimInInput<T>& s) {
  out.hypothesis("|e|^2 <= r^2 (error bound: gamma, or M for thm5)", squared_norm(s.e),
                 k.error_radius * k.error_radius);
  out.hypothesis("|p_hat|^2 <= rho_max^2 (estimate in D)", squared_norm(s.p_hat), k.rho_max * k.rho_max);
  out.hypothesis("|p|^2 <= rho_max^2 (truth in D)", squared_norm(s.p), k.rho_max * k.rho_max);
  if (opt.truth_in_safe_set) out.hypothesis("0 <= h(p) (truth in C, for replay)", T(0), barrier_h(s.p, k.condition.R));
}

template <class T>
ClaimValues<T> evaluate_everywhere_claim(Family family, const ClaimConstants<T>& k, const ClaimOptions& opt,
                                         const T* x) {
  ClaimValues<T> out;
  const ClaimInInput<T> s = everywhere_claim_in_input(family, k, x);
  const Vec2T<T> v(x[4], x[5]);
  add_everywhere_position_hypotheses(out, k, opt, s);
  add_input_hypotheses_and_conclusion(out, k, s, v,
                                      family == Family::centralized
                                          ? "2 p^T v <= alpha (|p|^2 - 4R^2) ((4.3) at the truth)"
                                          : "p^T v <= w alpha (|p|^2 - 4R^2) (4.5)");
  return out;
}

/// thm5.inclusion, coordinates x = [p̂_x, p̂_y, e_x, e_y], p = p̂ + e. Hypotheses: ‖e‖ ≤ M,
/// ‖p̂‖, ‖p‖ ≤ ρ_max and p̂ ∈ Ĉ: h(p̂) − γ_h M_δ1² − γ_h M_δ2² ≥ 0 (4.11) with M_δ1 = M_δ2 = M
/// (a parameter set has one ISS bound). Conclusion: p ∈ C (4.2), h(p) ≥ 0.
template <class T>
ClaimValues<T> evaluate_inclusion_claim(const ClaimConstants<T>& k, const T* x) {
  ClaimValues<T> out;
  const Vec2T<T> p_hat(x[0], x[1]);
  const Vec2T<T> e(x[2], x[3]);
  const Vec2T<T> p = p_hat + e;
  const ConditionParams<T>& c = k.condition;
  out.hypothesis("|e|^2 <= M^2 (ISS bound (4.7))", squared_norm(e), c.M * c.M);
  out.hypothesis("|p_hat|^2 <= rho_max^2 (estimate in D)", squared_norm(p_hat), k.rho_max * k.rho_max);
  out.hypothesis("|p|^2 <= rho_max^2 (truth in D)", squared_norm(p), k.rho_max * k.rho_max);
  out.hypothesis("gamma_h M^2 + gamma_h M^2 <= h(p_hat) (p_hat in C_hat, (4.11))",
                 c.gamma_h * c.M * c.M + c.gamma_h * c.M * c.M, barrier_h(p_hat, c.R));
  out.conclusion = {"0 <= h(p) (p in C, (4.2))", false, T(0), barrier_h(p, c.R)};
  out.quantity(p_hat);
  out.quantity(e);
  out.quantity(p);
  return out;
}

/// The two robots' half-planes of a pair with aligned frames: robot 1's at its estimate p̂ with share w,
/// robot 2's at its estimate −p̂ of robot 1 with share 1 − w (w_1 + w_2 = 1), the other constants shared.
template <class T>
std::array<HalfPlane<T>, 2> aligned_pair_halfplanes(Family family, const Vec2T<T>& p_hat,
                                                    const ConditionParams<T>& c1) {
  ConditionParams<T> c2 = c1;
  c2.w = T(1) - c1.w;
  return {family_halfplane(family, p_hat, c1), family_halfplane(family, Vec2T<T>(T(-p_hat(0)), T(-p_hat(1))), c2)};
}

/// thm5.decrease / thm5_decay.decrease, coordinates x = [p̂_x, p̂_y, v1_x, v1_y, v2_x, v2_y]: robot 1's
/// estimate p̂ and input v1, robot 2's input v2 at its estimate −p̂ (its frame aligned with robot 1's:
/// the proof of Theorem 5 sums (4.12) and (4.13) at one p̂^g, h and H being frame independent). Shares
/// w and 1 − w (Theorem 5's w_1 + w_2 = 1), one ISS bound M, Ṁ for both robots. Hypotheses: ‖p̂‖ ≤ ρ_max,
/// ‖v_i‖ ≤ k_b, F admits v1 at p̂ and v2 at −p̂. Conclusion: Ḣ ≥ −2αH, written −Ḣ ≤ 2αH, with
/// Ḣ = ḣ(p̂) − 4γ_h M Ṁ the rate of (4.10) along the relative motion, ḣ = −2(p̂ᵀv1 + (−p̂)ᵀv2).
template <class T>
ClaimValues<T> evaluate_decrease_claim(Family family, const ClaimConstants<T>& k, const T* x) {
  ClaimValues<T> out;
  const Vec2T<T> p_hat(x[0], x[1]);
  const Vec2T<T> q_hat(T(-x[0]), T(-x[1]));  // robot 2's estimate of robot 1, in its own (aligned) frame
  const Vec2T<T> v1(x[2], x[3]);
  const Vec2T<T> v2(x[4], x[5]);
  const ConditionParams<T>& c1 = k.condition;
  const auto [f1, f2] = aligned_pair_halfplanes(family, p_hat, c1);
  out.hypothesis("|p_hat|^2 <= rho_max^2 (estimate in D)", squared_norm(p_hat), k.rho_max * k.rho_max);
  out.hypothesis("|v1|^2 <= kb^2 (Assumption 1)", squared_norm(v1), k.speed_bound * k.speed_bound, false, true);
  out.hypothesis("|v2|^2 <= kb^2 (Assumption 1)", squared_norm(v2), k.speed_bound * k.speed_bound, false, true);
  out.hypothesis("F admits v1 at p_hat, share w (4.12)", dot(f1.a, v1), f1.b, false, true);
  out.hypothesis("F admits v2 at -p_hat, share 1 - w (4.13)", dot(f2.a, v2), f2.b, false, true);
  const T minus_h_dot = T(2) * (dot(p_hat, v1) + dot(q_hat, v2));
  const T minus_H_dot = minus_h_dot + T(4) * c1.gamma_h * c1.M * c1.Mdot;
  out.conclusion = {"-dH/dt <= 2 alpha H (H of (4.10): the comparison lemma's hypothesis)", false, minus_H_dot,
                    T(2) * c1.alpha * thm5_barrier_H(p_hat, c1), true};
  out.quantity(p_hat);
  out.quantity(v1);
  out.quantity(v2);
  return out;
}

/// `<family>.sampled`, coordinates x = [p̂_x, p̂_y, e_x, e_y, v_x, v_y, τ]: robot 1's estimate p̂, its error
/// e (p = p̂ + e) and its filtered input v at the sample; robot 2, its frame aligned with robot 1's, estimates
/// −p̂ (error −e in its frame) and applies −v with share 1 − w (the mirrored pair: any such instance is an
/// instance of the two-robot claim, so a witness here is a witness there). Both inputs are held for
/// τ ∈ [0, T_s]: the relative position is p(τ) = p + τ(v_2 − v_1) = p − 2τv. Hypotheses: ‖e‖ ≤ r, ‖p̂‖,
/// ‖p‖ ≤ ρ_max, p ∈ C (the family's safe set, h(p) ≥ 0), ‖v‖ ≤ k_b, F admits v at p̂ and −v at −p̂.
/// Conclusion: h(p(τ)) ≥ 0 — the true distance stays ≥ 2R over the hold.
template <class T>
ClaimValues<T> evaluate_sampled_claim(Family family, const ClaimConstants<T>& k, const T* x) {
  ClaimValues<T> out;
  const Vec2T<T> p_hat(x[0], x[1]);
  const Vec2T<T> e(x[2], x[3]);
  const Vec2T<T> p = p_hat + e;
  const Vec2T<T> v1(x[4], x[5]);
  const Vec2T<T> v2(T(-x[4]), T(-x[5]));
  const T& tau = x[6];
  const ConditionParams<T>& c1 = k.condition;
  const auto [f1, f2] = aligned_pair_halfplanes(family, p_hat, c1);
  out.hypothesis("|e|^2 <= r^2 (error bound: gamma, or M for thm5)", squared_norm(e), k.error_radius * k.error_radius);
  out.hypothesis("|p_hat|^2 <= rho_max^2 (estimate in D)", squared_norm(p_hat), k.rho_max * k.rho_max);
  out.hypothesis("|p|^2 <= rho_max^2 (truth in D)", squared_norm(p), k.rho_max * k.rho_max);
  out.hypothesis("0 <= h(p) (truth in C at the sample)", T(0), barrier_h(p, c1.R));
  out.hypothesis("|v|^2 <= kb^2 (Assumption 1)", squared_norm(v1), k.speed_bound * k.speed_bound, false, true);
  out.hypothesis("F admits v1 = v at p_hat, share w", dot(f1.a, v1), f1.b, false, true);
  out.hypothesis("F admits v2 = -v at -p_hat, share 1 - w", dot(f2.a, v2), f2.b, false, true);
  out.conclusion = {"0 <= h(p + tau (v2 - v1)) (distance >= 2R while the inputs are held)", false, T(0),
                    barrier_h(held_input_relative_position(p, v1, v2, tau), c1.R), true};
  out.quantity(p_hat);
  out.quantity(e);
  out.quantity(p);
  out.quantity(v1);
  return out;
}

/// activation.range, coordinates x = [ρ, δ, u_x, u_y, τ]: at a sample the true centre distance is ρ and the
/// smallest measured range is ρ + δ with |δ| ≤ ε (the worst range error: the range noise's bound plus the tags'
/// lever, docs/theory.md "Activation range"). The filters act only below r_act, so with ρ + δ ≥ r_act they are
/// inactive and both robots may apply any admissible input over the hold: whatever the headings and yaw rates,
/// the relative position moves at a rate of norm ≤ ‖v_1‖ + ‖v_2‖ ≤ 2s (s the largest speed in U_ad ∩ {‖v‖ ≤ k_b}),
/// so p(τ) ∈ p + τ·{‖u‖ ≤ 2s}, and the disc being rotation invariant p = (ρ, 0) loses nothing. Hypotheses:
/// r_act ≤ ρ + δ, ‖u‖² ≤ (2s)². Conclusion: h(p + τu) ≥ 0 (4.1) — the distance stays ≥ 2R until the next sample,
/// where the filter acts.
template <class T>
ClaimValues<T> evaluate_activation_claim(const ClaimConstants<T>& k, const T* x) {
  ClaimValues<T> out;
  const T& rho = x[0];
  const T& delta = x[1];
  const Vec2T<T> u(x[2], x[3]);
  const T& tau = x[4];
  const Vec2T<T> p(rho, T(0));
  const T closing = T(2) * k.speed_bound;
  out.hypothesis("r_act <= rho + delta (filters inactive: smallest measured range not below r_act)",
                 T(k.activation_range), T(rho + delta));
  out.hypothesis("|u|^2 <= (2 s)^2 (both robots at admissible speeds, any headings)", squared_norm(u),
                 closing * closing, false, true);
  const Vec2T<T> p_tau(p(0) + tau * u(0), p(1) + tau * u(1));
  out.conclusion = {"0 <= h(p + tau u) (distance >= 2R until the filter acts)", false, T(0),
                    barrier_h(p_tau, k.condition.R), true};
  out.quantity(p);
  out.quantity(u);
  out.quantity(p_tau);
  return out;
}

/// activation.range in closed form: the claim holds exactly when r_act − ε − 2sT_s ≥ 2R (the triangle inequality
/// ‖p + τu‖ ≥ ρ − τ‖u‖ ≥ r_act − ε − 2sT_s, attained at δ = ε, u = −2s e_x, τ = T_s). Returns
/// r_act − ε − 2sT_s, the smallest distance the claim's hypotheses allow over the hold; the smallest safe
/// activation range is 2R + ε + 2sT_s.
template <class T>
T activation_closest_distance(const ClaimConstants<T>& k, const T& hold_time) {
  return T(k.activation_range) - k.error_radius - T(2) * k.speed_bound * hold_time;
}
template <class T>
T smallest_safe_activation_range(const ClaimConstants<T>& k, const T& hold_time) {
  return T(2) * k.condition.R + k.error_radius + T(2) * k.speed_bound * hold_time;
}

/// lipschitz.linear / lipschitz.squared, coordinates x = [p_x, p_y, q_x, q_y] with p, q ∈ D.
/// Conclusion: |h(p) − h(q)| ≤ γ_h‖p − q‖ (§2.4.1) or ≤ γ_h‖p − q‖² (the form behind (4.10)–(4.11)).
template <class T>
ClaimValues<T> evaluate_lipschitz_claim(bool squared, const ClaimConstants<T>& k, const T* x) {
  ClaimValues<T> out;
  const Vec2T<T> p(x[0], x[1]);
  const Vec2T<T> q(x[2], x[3]);
  out.hypothesis("|p|^2 <= rho_max^2 (p in D)", squared_norm(p), k.rho_max * k.rho_max);
  out.hypothesis("|q|^2 <= rho_max^2 (q in D)", squared_norm(q), k.rho_max * k.rho_max);
  const T dh = barrier_h(p, k.condition.R) - barrier_h(q, k.condition.R);
  const T abs_dh = scalar_max(dh, T(-dh));
  const T dist2 = squared_norm(Vec2T<T>(p - q));
  if (squared) out.conclusion = {"|h(p) - h(q)| <= gamma_h |p - q|^2", false, abs_dh, k.condition.gamma_h * dist2};
  else
    out.conclusion = {"|h(p) - h(q)| <= gamma_h |p - q| (2.4.1)", false, abs_dh,
                      k.condition.gamma_h * scalar_sqrt(dist2)};
  out.quantity(p);
  out.quantity(q);
  return out;
}

/// The claim table: each id's stable name, form and family (header-only, so that the proof checker,
/// which links no analysis library, reads the same table).
struct ClaimRow {
  ClaimId id;
  std::string_view name;
  ClaimForm form;
  Family family;
};

inline constexpr std::array<ClaimRow, 26> kClaims{{
    {ClaimId::lipschitz_linear, "lipschitz.linear", ClaimForm::lipschitz_linear, Family::cor1},
    {ClaimId::lipschitz_squared, "lipschitz.squared", ClaimForm::lipschitz_squared, Family::cor1},
    {ClaimId::thm5_inclusion, "thm5.inclusion", ClaimForm::inclusion, Family::thm5},
    {ClaimId::cor1_boundary, "cor1.boundary", ClaimForm::boundary, Family::cor1},
    {ClaimId::cor1_everywhere, "cor1.everywhere", ClaimForm::everywhere, Family::cor1},
    {ClaimId::prop1_boundary, "prop1.boundary", ClaimForm::boundary, Family::prop1},
    {ClaimId::prop1_everywhere, "prop1.everywhere", ClaimForm::everywhere, Family::prop1},
    {ClaimId::prop2_boundary, "prop2.boundary", ClaimForm::boundary, Family::prop2},
    {ClaimId::prop2_everywhere, "prop2.everywhere", ClaimForm::everywhere, Family::prop2},
    {ClaimId::thm5_boundary, "thm5.boundary", ClaimForm::boundary, Family::thm5},
    {ClaimId::thm5_everywhere, "thm5.everywhere", ClaimForm::everywhere, Family::thm5},
    {ClaimId::thm6_boundary, "thm6.boundary", ClaimForm::boundary, Family::thm6},
    {ClaimId::thm6_everywhere, "thm6.everywhere", ClaimForm::everywhere, Family::thm6},
    {ClaimId::thm6_markov, "thm6.markov", ClaimForm::markov, Family::thm6},
    {ClaimId::thm5_decrease, "thm5.decrease", ClaimForm::decrease, Family::thm5},
    {ClaimId::thm5_decay_boundary, "thm5_decay.boundary", ClaimForm::boundary, Family::thm5_decay},
    {ClaimId::thm5_decay_everywhere, "thm5_decay.everywhere", ClaimForm::everywhere, Family::thm5_decay},
    {ClaimId::thm5_decay_decrease, "thm5_decay.decrease", ClaimForm::decrease, Family::thm5_decay},
    {ClaimId::cor1_sampled, "cor1.sampled", ClaimForm::sampled, Family::cor1},
    {ClaimId::prop1_sampled, "prop1.sampled", ClaimForm::sampled, Family::prop1},
    {ClaimId::prop2_sampled, "prop2.sampled", ClaimForm::sampled, Family::prop2},
    {ClaimId::thm5_sampled, "thm5.sampled", ClaimForm::sampled, Family::thm5},
    {ClaimId::thm6_sampled, "thm6.sampled", ClaimForm::sampled, Family::thm6},
    {ClaimId::activation_range, "activation.range", ClaimForm::activation, Family::none},
    {ClaimId::centralized_boundary, "centralized.boundary", ClaimForm::boundary, Family::centralized},
    {ClaimId::centralized_everywhere, "centralized.everywhere", ClaimForm::everywhere, Family::centralized},
}};

inline const ClaimRow& claim_row(ClaimId id) {
  for (const auto& r : kClaims)
    if (r.id == id) return r;
  return kClaims[0];
}
inline ClaimForm claim_form(ClaimId id) { return claim_row(id).form; }
/// The family a `<family>.boundary` / `<family>.everywhere` claim is about (cor1 for the others).
inline Family claim_family(ClaimId id) { return claim_row(id).family; }
/// "lipschitz.linear", "cor1.boundary", ... (DESIGN.md).
inline std::string_view claim_name(ClaimId id) { return claim_row(id).name; }
inline std::optional<ClaimId> claim_from_name(std::string_view name) {
  for (const auto& r : kClaims)
    if (r.name == name) return r.id;
  return std::nullopt;
}
/// Number of coordinates of a pointwise claim (0 for thm6.markov).
inline int claim_dimension(ClaimId id) {
  switch (claim_form(id)) {
    case ClaimForm::boundary: return 5;
    case ClaimForm::sampled: return 7;
    case ClaimForm::activation: return 5;
    case ClaimForm::everywhere:
    case ClaimForm::decrease: return 6;
    case ClaimForm::inclusion:
    case ClaimForm::lipschitz_linear:
    case ClaimForm::lipschitz_squared: return 4;
    case ClaimForm::markov: break;
  }
  return 0;
}

/// The box of a claim's coordinates, in the order of its function above: positions in [−ρ_max, ρ_max]²,
/// errors in [−r, r]² (r = error_radius), velocities in U_ad ∩ [−k_b, k_b]², the circle chart c ∈ [−2, 2]
/// and τ ∈ [0, T_s] (activation.range: ρ ∈ [0, ρ_max], δ ∈ [−ε, ε], u ∈ [−2s, 2s]², τ). verify::make_claim names these coordinates; the proof checker rebuilds the box.
template <class T>
struct ClaimBox {
  int n = 0;
  std::array<T, 7> lo{}, hi{};
  void add(const T& l, const T& h) {
    lo[static_cast<std::size_t>(n)] = l;
    hi[static_cast<std::size_t>(n++)] = h;
  }
};

template <class T>
ClaimBox<T> claim_domain(ClaimId id, const ClaimConstants<T>& k, const Vec2T<T>& v_box_lo, const Vec2T<T>& v_box_hi,
                         const T& Ts) {
  ClaimBox<T> b;
  const T rho = k.rho_max, r = k.error_radius, kb = k.speed_bound;
  const T v_lo[2] = {scalar_max(v_box_lo(0), T(-kb)), scalar_max(v_box_lo(1), T(-kb))};
  const T v_hi[2] = {T(-scalar_max(T(-v_box_hi(0)), T(-kb))), T(-scalar_max(T(-v_box_hi(1)), T(-kb)))};
  auto point = [&] { b.add(T(-rho), rho), b.add(T(-rho), rho); };
  auto error = [&] { b.add(T(-r), r), b.add(T(-r), r); };
  auto velocity = [&] { b.add(v_lo[0], v_hi[0]), b.add(v_lo[1], v_hi[1]); };
  switch (claim_form(id)) {
    case ClaimForm::boundary: b.add(T(-2), T(2)), error(), velocity(); break;
    case ClaimForm::everywhere: point(), error(), velocity(); break;
    case ClaimForm::inclusion: point(), error(); break;
    case ClaimForm::decrease: point(), velocity(), velocity(); break;
    case ClaimForm::sampled: point(), error(), velocity(), b.add(T(0), Ts); break;
    case ClaimForm::activation:  // [ρ, δ, u, τ]: r is the worst range error ε, k_b the largest admissible speed s
      b.add(T(0), rho), b.add(T(-r), r), b.add(T(-2) * kb, T(2) * kb), b.add(T(-2) * kb, T(2) * kb), b.add(T(0), Ts);
      break;
    case ClaimForm::lipschitz_linear:
    case ClaimForm::lipschitz_squared: point(), point(); break;
    case ClaimForm::markov: break;
  }
  return b;
}

/// Dispatch: the claim `id` at coordinates x (claim_dimension(id) of them). Not for thm6.markov.
template <class T>
ClaimValues<T> evaluate_claim(ClaimId id, const ClaimConstants<T>& k, const ClaimOptions& opt, const T* x) {
  switch (claim_form(id)) {
    case ClaimForm::boundary: return evaluate_boundary_claim(claim_family(id), k, x);
    case ClaimForm::everywhere: return evaluate_everywhere_claim(claim_family(id), k, opt, x);
    case ClaimForm::inclusion: return evaluate_inclusion_claim(k, x);
    case ClaimForm::lipschitz_linear: return evaluate_lipschitz_claim(false, k, x);
    case ClaimForm::lipschitz_squared: return evaluate_lipschitz_claim(true, k, x);
    case ClaimForm::decrease: return evaluate_decrease_claim(claim_family(id), k, x);
    case ClaimForm::sampled: return evaluate_sampled_claim(claim_family(id), k, x);
    case ClaimForm::activation: return evaluate_activation_claim(k, x);
    case ClaimForm::markov: break;
  }
  return {};
}

}  // namespace relsafe::verify
