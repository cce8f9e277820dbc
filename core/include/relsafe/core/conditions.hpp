#pragma once
/// @file conditions.hpp
/// The barrier h (4.1) and every decentralized safety condition of the thesis, each written once as
/// a half-plane a(p̂)^T v ≤ b(p̂, params) in the robot's own body-frame velocity v, templated on the
/// scalar type so that the filter (double), the prover (intervals) and the witness re-check (exact
/// numbers) evaluate the same formula. See docs/theory.md for the equation map.
///
/// All families use the linear extended class-K function α(r) = α·r.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>

#include "relsafe/core/scalar.hpp"
#include "relsafe/core/se2.hpp"

namespace relsafe {

/// aᵀv ≤ b. `slack(v)` = b − aᵀv ≥ 0 exactly when v is admitted.
template <class T>
struct HalfPlane {
  Vec2T<T> a;
  T b;
  T slack(const Vec2T<T>& v) const { return b - (a(0) * v(0) + a(1) * v(1)); }
};

/// The constants one robot's condition depends on (its own share w and error bound γ).
template <class T>
struct ConditionParams {
  T R;        ///< safety radius: collision iff ‖p‖ < 2R
  T alpha;    ///< gain of α(r) = α·r
  T w;        ///< this robot's share, w_1 + w_2 = 1
  T gamma;    ///< bound on ‖e‖ (Prop 1, Prop 2)
  T kb;       ///< speed bound ‖v‖ ≤ k_b (Assumption 1/2)
  T eta;      ///< PrCBF risk η (Thm 6)
  T M;        ///< ISS error bound M(t) (Thm 5)
  T Mdot;     ///< its derivative Ṁ(t)
  T gamma_h;  ///< Lipschitz constant of h on the domain (Thm 5)
  T m1;       ///< E‖e‖ (Thm 6)
  T m2;       ///< E‖e‖² (Thm 6)

  /// Every constant converted by `to` (e.g. an exact conversion that refuses non-finite values).
  template <class U, class Convert>
  ConditionParams<U> cast(Convert to) const {
    return {to(R), to(alpha), to(w), to(gamma), to(kb), to(eta), to(M), to(Mdot), to(gamma_h), to(m1), to(m2)};
  }
  template <class U>
  ConditionParams<U> cast() const {
    return cast<U>([](const T& x) { return U(x); });
  }
};

/// h(p) = ‖p‖² − 4R² (4.1); frame-independent.
template <class T>
T barrier_h(const Vec2T<T>& p, const T& R) {
  return p(0) * p(0) + p(1) * p(1) - T(4) * R * R;
}

/// ∇h(p) = 2p.
template <class T>
Vec2T<T> J_barrier_h_p(const Vec2T<T>& p) {
  return T(2) * p;
}

/// Corollary 1 (4.5): p̂ᵀv ≤ w α(‖p̂‖² − 4R²).
template <class T>
HalfPlane<T> cor1_halfplane(const Vec2T<T>& p_hat, const ConditionParams<T>& c) {
  return {p_hat, c.w * c.alpha * barrier_h(p_hat, c.R)};
}

/// Proposition 1: p̂ᵀv + γ k_b ≤ w α(max{‖p̂‖ − γ, 0}² − 4R²).
template <class T>
HalfPlane<T> prop1_halfplane(const Vec2T<T>& p_hat, const ConditionParams<T>& c) {
  const T norm = scalar_sqrt(T(p_hat(0) * p_hat(0) + p_hat(1) * p_hat(1)));
  const T shrunk = scalar_max(T(norm - c.gamma), T(0));
  return {p_hat, c.w * c.alpha * (shrunk * shrunk - T(4) * c.R * c.R) - c.gamma * c.kb};
}

/// Proposition 2: p̂ᵀv + γ k_b ≤ w α(‖p̂‖² − 4R² − 4Rγ − γ²).
template <class T>
HalfPlane<T> prop2_halfplane(const Vec2T<T>& p_hat, const ConditionParams<T>& c) {
  const T margin = T(4) * c.R * c.gamma + c.gamma * c.gamma;
  return {p_hat, c.w * c.alpha * (barrier_h(p_hat, c.R) - margin) - c.gamma * c.kb};
}

/// Theorem 5 (4.12): p̂ᵀv ≤ w α h(p̂) − 2αγ_h M² − 2γ_h M Ṁ.
template <class T>
HalfPlane<T> thm5_halfplane(const Vec2T<T>& p_hat, const ConditionParams<T>& c) {
  return {p_hat, c.w * c.alpha * barrier_h(p_hat, c.R) - T(2) * c.alpha * c.gamma_h * c.M * c.M -
                     T(2) * c.gamma_h * c.M * c.Mdot};
}

/// What the proof of Theorem 5 needs: p̂ᵀv ≤ w α h(p̂) − αγ_h M² − γ_h M Ṁ. Summing (4.12) and (4.13)
/// gives only Ḣ ≥ −2αH + 2γ_h Σ_i M_i(αM_i + Ṁ_i) for H of (4.10), which is not Ḣ ≥ −2αH when
/// Ṁ < −αM (Remark 3's own Ṁ = −(α + 1)M); summing this pair gives Ḣ ≥ −2αH for every Ṁ
/// (docs/theory.md). Equal to (4.12) when Ṁ = −αM.
template <class T>
HalfPlane<T> thm5_decay_halfplane(const Vec2T<T>& p_hat, const ConditionParams<T>& c) {
  return {p_hat, c.w * c.alpha * barrier_h(p_hat, c.R) - c.alpha * c.gamma_h * c.M * c.M - c.gamma_h * c.M * c.Mdot};
}

/// H = h(p̂) − γ_h M_δ1² − γ_h M_δ2² (4.10), with one ISS bound M for both robots.
template <class T>
T thm5_barrier_H(const Vec2T<T>& p_hat, const ConditionParams<T>& c) {
  return barrier_h(p_hat, c.R) - c.gamma_h * c.M * c.M - c.gamma_h * c.M * c.M;
}

/// Γ₁(r) = k_b r + w α(r² + 4R r) at ‖e‖ = r: the most the estimation error can cost the barrier's
/// derivative in the proof of Theorem 6, so that C̄₁ (5.11) is the event Γ₁ > wα h(p̂) − p̂ᵀv.
template <class T>
T thm6_gamma1(const T& r, const ConditionParams<T>& c) {
  return c.kb * r + c.w * c.alpha * (r * r + T(4) * c.R * r);
}

/// E Γ₁ = k_b E‖e‖ + w α(E‖e‖² + 4R E‖e‖): Γ₁ is linear in the moments m1 = E‖e‖ and m2 = E‖e‖².
template <class T>
T thm6_expected_gamma1(const T& m1, const T& m2, const ConditionParams<T>& c) {
  return c.kb * m1 + c.w * c.alpha * (m2 + T(4) * c.R * m1);
}

/// Theorem 6 / PrCBF (5.17): p̂ᵀv + (2/η) E Γ₁ ≤ w α(‖p̂‖² − 4R²), E Γ₁ at the moments c.m1, c.m2.
template <class T>
HalfPlane<T> thm6_halfplane(const Vec2T<T>& p_hat, const ConditionParams<T>& c) {
  return {p_hat, c.w * c.alpha * barrier_h(p_hat, c.R) - T(2) / c.eta * thm6_expected_gamma1(c.m1, c.m2, c)};
}

/// The decentralized families (one robot's half-plane), plus `none` (no filter) and `centralized`
/// (Theorem 4, both robots' inputs chosen jointly; a reference, see centralized_halfplane).
/// `thm5_decay` is Theorem 5 with the condition its proof needs (thm5_decay_halfplane).
enum class Family { none, centralized, cor1, prop1, prop2, thm5, thm6, thm5_decay };

std::string_view family_name(Family f);
std::optional<Family> family_from_name(std::string_view name);
/// "none, centralized, cor1, prop1, prop2, thm5, thm6, thm5_decay"
std::string family_list();

/// The half-plane of a decentralized family. `Family::none` admits everything (a = 0, b = 0);
/// `Family::centralized` is not a one-robot half-plane and must not be passed here.
template <class T>
HalfPlane<T> family_halfplane(Family f, const Vec2T<T>& p_hat, const ConditionParams<T>& c) {
  switch (f) {
    case Family::cor1: return cor1_halfplane(p_hat, c);
    case Family::prop1: return prop1_halfplane(p_hat, c);
    case Family::prop2: return prop2_halfplane(p_hat, c);
    case Family::thm5: return thm5_halfplane(p_hat, c);
    case Family::thm6: return thm6_halfplane(p_hat, c);
    case Family::thm5_decay: return thm5_decay_halfplane(p_hat, c);
    case Family::none:
    case Family::centralized: break;
  }
  return {Vec2T<T>(T(0), T(0)), T(0)};
}

/// Theorem 4 (4.3), both robots at once: [p_12^1; p_21^2]ᵀ [v_1; v_2] ≤ α h(p_12).
template <class T>
struct HalfPlane4 {
  Eigen::Matrix<T, 4, 1> a;
  T b;
};
template <class T>
HalfPlane4<T> centralized_halfplane(const Vec2T<T>& p12_1, const Vec2T<T>& p21_2, const T& R, const T& alpha) {
  HalfPlane4<T> hp;
  hp.a << p12_1(0), p12_1(1), p21_2(0), p21_2(1);
  hp.b = alpha * barrier_h(p12_1, R);
  return hp;
}

}  // namespace relsafe
