#include "relsafe/verify/markov.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "relsafe/core/safety_filter.hpp"

namespace relsafe::verify {

namespace {

/// (2/π)∫₀^{π/2} f(φ) dφ for f monotone on [0, π/2]: trapezoidal value, error ≤ |f(π/2) − f(0)|/(2N)
/// (the integral lies between the left and right sums, the trapezoid is their mean).
template <class F>
TailProbability monotone_quarter_average(F&& f, int panels) {
  const int n = std::max(panels, 1);
  const double h = 0.5 * std::numbers::pi / n;
  const double f0 = f(0.0), fn = f(0.5 * std::numbers::pi);
  double interior = 0.0;
  for (int i = 1; i < n; ++i) interior += f(i * h);
  const double trapezoid = (0.5 * (f0 + fn) + interior) / n;  // (2/π)·h·Σ = Σ/n
  // Rounding in the sum: n additions of terms ≤ max|f|, relative error ~ n·ε.
  const double rounding = 4.0 * n * std::numeric_limits<double>::epsilon() * std::max(std::abs(f0), std::abs(fn));
  return {trapezoid, std::abs(fn - f0) / (2.0 * n) + rounding};
}

Eigen::Vector2d eigenvalues_desc(const Mat2& P) {
  const Eigen::SelfAdjointEigenSolver<Mat2> es(0.5 * (P + P.transpose()));
  const Eigen::Vector2d ev = es.eigenvalues().cwiseMax(0.0);  // ascending
  return {ev(1), ev(0)};
}

}  // namespace

TailProbability gaussian_norm_tail(const Mat2& P, double r, int panels) {
  if (!(r > 0.0)) return {1.0, 0.0};
  const Eigen::Vector2d lam = eigenvalues_desc(P);
  if (!(lam(0) > 0.0)) return {0.0, 0.0};  // e = 0 almost surely
  const double r2 = r * r;
  return monotone_quarter_average(
      [&](double phi) {
        const double c = std::cos(phi), s = std::sin(phi);
        const double var = lam(0) * c * c + lam(1) * s * s;
        return var > 0.0 ? std::exp(-r2 / (2.0 * var)) : 0.0;
      },
      panels);
}

TailProbability gaussian_norm_mean(const Mat2& P, int panels) {
  const Eigen::Vector2d lam = eigenvalues_desc(P);
  const TailProbability avg = monotone_quarter_average(
      [&](double phi) {
        const double c = std::cos(phi), s = std::sin(phi);
        return std::sqrt(lam(0) * c * c + lam(1) * s * s);
      },
      panels);
  const double k = std::sqrt(0.5 * std::numbers::pi);  // E of a χ₂ radius
  return {k * avg.value, k * avg.error_bound};
}

WorstCaseTail worst_case_tail(double m1, double m2, double t) {
  WorstCaseTail w;
  if (t < m1) {
    w.sup = 1.0;
    w.regime = "all mass above t";
    w.extremal = {m1, m1, 1.0};
    return w;
  }
  const double var = std::max(m2 - m1 * m1, 0.0);
  if (m1 > 0.0 && t < m2 / m1) {
    w.sup = m1 / t;
    w.regime = "Markov (mean only; approached, not attained)";
    w.extremal = {0.0, t, m1 / t};
    return w;
  }
  if (var == 0.0) {
    w.sup = 0.0;
    w.regime = "point mass at E|e| (no variance)";
    w.extremal = {m1, m1, 0.0};
    return w;
  }
  const double d = t - m1;
  w.sup = var / (var + d * d);
  w.regime = "Cantelli (two-point; approached from above)";
  w.extremal = {m1 - var / d, t, w.sup};
  return w;
}

double worst_case_tail_bounded_moments(double m1, double m2, double t) {
  if (!(t > 0.0)) return 1.0;
  return std::min({1.0, m1 / t, m2 / (t * t)});
}

MarkovReport analyze_markov_step(const ConditionParams<double>& c, const std::optional<Mat2>& covariance) {
  MarkovReport rep;
  if (covariance) {
    const ErrorMoments mom = moments_from_covariance(*covariance);  // as the filter takes them
    rep.m1 = mom.m1;
    rep.m2 = mom.m2;
    rep.moments_source = "covariance (E|e| <= sqrt(tr P), E|e|^2 = tr P, as the filter takes them)";
    rep.covariance = *covariance;
    rep.covariance_source = "given";
  } else {
    rep.m1 = c.m1;
    rep.m2 = c.m2;
    rep.moments_source = "parameter set (safety.moments)";
    rep.covariance = 0.5 * c.m2 * Mat2::Identity();
    rep.covariance_source = "isotropic with tr P = m2 (an assumption: the set gives moments only)";
  }
  const double wa = c.w * c.alpha;
  rep.expected_gamma1 = thm6_expected_gamma1(rep.m1, rep.m2, c);
  rep.z = 2.0 / c.eta * rep.expected_gamma1;  // (5.17) ⇔ z ≥ (2/η) E Γ₁
  rep.eta_half = 0.5 * c.eta;
  rep.markov_bound = rep.z > 0.0 ? rep.expected_gamma1 / rep.z : 1.0;
  // thm6_gamma1(r) = z*: wα r² + (k_b + 4Rwα) r − z* = 0, positive root.
  const double b = c.kb + 4.0 * c.R * wa;
  rep.r_threshold = wa > 0.0 ? (-b + std::sqrt(b * b + 4.0 * wa * rep.z)) / (2.0 * wa) : rep.z / b;
  rep.gaussian = gaussian_norm_tail(rep.covariance, rep.r_threshold);
  rep.gaussian_m1 = gaussian_norm_mean(rep.covariance).value;
  rep.worst_case = worst_case_tail(rep.m1, rep.m2, rep.r_threshold);
  rep.worst_case_gaussian_moments = worst_case_tail(rep.gaussian_m1, rep.covariance.trace(), rep.r_threshold);
  rep.worst_case_bounded = worst_case_tail_bounded_moments(rep.m1, rep.m2, rep.r_threshold);
  const double inf = std::numeric_limits<double>::infinity();
  rep.conservatism_worst_case = rep.worst_case.sup > 0.0 ? rep.eta_half / rep.worst_case.sup : inf;
  rep.conservatism_gaussian = rep.gaussian.value > 0.0 ? rep.eta_half / rep.gaussian.value : inf;
  return rep;
}

}  // namespace relsafe::verify
