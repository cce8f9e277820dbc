#pragma once
/// @file markov.hpp
/// Theorem 6's Markov step, quantified. The proof of Theorem 6 bounds the probability that the true
/// decentralized constraint fails,
///   P(C̄₁) = P(Γ₁ > z),  Γ₁ = k_b‖e‖ + wα(‖e‖² + 4R‖e‖),  z = wα(‖p̂‖² − 4R²) − p̂ᵀv   (5.11),
/// by Markov's inequality P(Γ₁ > z) ≤ E Γ₁ / z, and (5.17) makes that bound ≤ η/2. The probability
/// is largest at the smallest z (5.17) admits, z* = (2/η)·E Γ₁, where the Markov bound is exactly η/2.
/// This module computes, at z*, what the probability really is:
///   - for a Gaussian error e ~ N(0, P) (numerically, with a rigorous error bound), and
///   - in the worst case over all distributions of ‖e‖ ≥ 0 with the given moments (a closed form:
///     Markov's bound with the mean only, Cantelli's with the variance, and their nonnegative
///     version; the extremal distributions have two points),
/// and how conservative η/2 is against each.
#include <optional>
#include <string>

#include "relsafe/core/conditions.hpp"
#include "relsafe/core/se2.hpp"

namespace relsafe::verify {

/// A probability computed numerically: |exact − value| ≤ error_bound.
struct TailProbability {
  double value = 0.0;
  double error_bound = 0.0;
};

/// P(‖e‖ > r) for e ~ N(0, P), P a 2×2 covariance (symmetric PSD). With λ₁ ≥ λ₂ its eigenvalues,
///   P(‖e‖ > r) = (2/π) ∫₀^{π/2} exp(−r² / (2(λ₁cos²φ + λ₂sin²φ))) dφ,
/// whose integrand is monotone on [0, π/2]: the left and right Riemann sums on `panels` panels
/// bracket the integral, the trapezoidal value lies between them and error_bound is half their
/// difference (plus a floating-point allowance).
TailProbability gaussian_norm_tail(const Mat2& P, double r, int panels = 1 << 16);

/// E‖e‖ for e ~ N(0, P): √(π/2)·(2/π) ∫₀^{π/2} √(λ₁cos²φ + λ₂sin²φ) dφ, bracketed the same way.
TailProbability gaussian_norm_mean(const Mat2& P, int panels = 1 << 16);

/// A distribution of r = ‖e‖ on two points: P(r = high) = p_high, P(r = low) = 1 − p_high.
struct TwoPointDistribution {
  double low = 0.0;
  double high = 0.0;
  double p_high = 0.0;
};

/// sup P(r > t) over r ≥ 0 with E r = m1 and E r² = m2 (m1² ≤ m2):
///   t < m1:                 1 (all the mass can sit above t);
///   m1 ≤ t < m2/m1:         m1/t (Markov with the mean; not attained: mass 1 − m1/t at 0, m1/t at t,
///                           and a vanishing mass far out that carries the missing second moment);
///   t ≥ m2/m1:              σ²/(σ² + (t − m1)²), σ² = m2 − m1² (Cantelli; the two points
///                           m1 − σ²/(t − m1) ≥ 0 and t, approached from above for the strict ">").
struct WorstCaseTail {
  double sup = 0.0;
  std::string regime;               ///< "all mass above t", "Markov (mean only)", "Cantelli (two-point)"
  TwoPointDistribution extremal{};  ///< the (limiting) extremal distribution
};
WorstCaseTail worst_case_tail(double m1, double m2, double t);

/// sup P(r > t) over r ≥ 0 with E r ≤ m1 and E r² ≤ m2 (Assumption 2 gives bounds, not values):
/// min(1, m1/t, m2/t²), attained in the limit by mass on {0, t⁺}.
double worst_case_tail_bounded_moments(double m1, double m2, double t);

struct MarkovReport {
  // inputs
  double m1 = 0.0, m2 = 0.0;       ///< moments fed to (5.17): E‖e‖, E‖e‖²
  std::string moments_source;      ///< "parameter set" or "covariance (E|e| <= sqrt(tr P), E|e|^2 = tr P)"
  Mat2 covariance = Mat2::Zero();  ///< Gaussian used for the Gaussian column
  std::string covariance_source;   ///< "given" or "isotropic, tr P = m2 (assumption)"
  double gaussian_m1 = 0.0;        ///< E‖e‖ of that Gaussian (worst case is taken with its moments)
  // the step
  double expected_gamma1 = 0.0;  ///< E Γ₁ = k_b m1 + wα(m2 + 4R m1)
  double z = 0.0;                ///< z* = (2/η) E Γ₁, the smallest z admitted by (5.17)
  double r_threshold = 0.0;      ///< Γ₁(r) = z*: the constraint fails iff ‖e‖ > r_threshold
  double markov_bound = 0.0;     ///< E Γ₁ / z* = η/2
  double eta_half = 0.0;
  TailProbability gaussian;  ///< P(Γ₁ > z*) for e ~ N(0, covariance)
  WorstCaseTail worst_case;  ///< over ‖e‖ ≥ 0 with E‖e‖ = m1, E‖e‖² = m2 (the moments of (5.17))
  WorstCaseTail worst_case_gaussian_moments;  ///< over ‖e‖ ≥ 0 with the Gaussian's E‖e‖ and E‖e‖²
  double worst_case_bounded = 0.0;            ///< over E‖e‖ ≤ m1, E‖e‖² ≤ m2
  /// How conservative η/2 is: η/2 divided by each probability (∞ when the probability is 0).
  double conservatism_worst_case = 0.0;
  double conservatism_gaussian = 0.0;
};

/// The Markov step of Theorem 6 for one robot's constants `c` (R, α, w, k_b, η and the moments
/// c.m1, c.m2). With `covariance` the moments come from it as the filter takes them
/// (moments_from_covariance: E‖e‖ ≤ √tr P, E‖e‖² = tr P) and the Gaussian column uses it; without,
/// the Gaussian is isotropic with tr P = m2 (stated in covariance_source).
MarkovReport analyze_markov_step(const ConditionParams<double>& c, const std::optional<Mat2>& covariance = {});

}  // namespace relsafe::verify
