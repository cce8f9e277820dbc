#include "relsafe/sim/consistency.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace relsafe {

double regularized_gamma_p(double a, double x) {
  if (!(a > 0.0) || x < 0.0) throw std::invalid_argument("regularized_gamma_p: need a > 0, x >= 0");
  if (x == 0.0) return 0.0;
  const double gln = std::lgamma(a);
  if (x < a + 1.0) {  // series: γ(a,x) = e^{-x} x^a Σ x^n / (a(a+1)…(a+n))
    double ap = a, sum = 1.0 / a, del = sum;
    for (int n = 0; n < 100000; ++n) {
      ap += 1.0;
      del *= x / ap;
      sum += del;
      if (std::abs(del) < std::abs(sum) * 1e-16) break;
    }
    return std::min(1.0, sum * std::exp(-x + a * std::log(x) - gln));
  }
  // Continued fraction for Q(a,x) (modified Lentz).
  constexpr double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 100000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) < 1e-16) break;
  }
  return std::max(0.0, 1.0 - std::exp(-x + a * std::log(x) - gln) * h);
}

double chi2_cdf(double x, double dof) { return x <= 0.0 ? 0.0 : regularized_gamma_p(0.5 * dof, 0.5 * x); }

double chi2_quantile(double p, double dof) {
  if (!(p > 0.0 && p < 1.0) || !(dof > 0.0)) throw std::invalid_argument("chi2_quantile: need 0 < p < 1, dof > 0");
  double lo = 0.0, hi = dof + 10.0 * std::sqrt(2.0 * dof) + 50.0;
  while (chi2_cdf(hi, dof) < p) hi *= 2.0;
  for (int i = 0; i < 400 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chi2_cdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

NeesBand anees_band(int dof, int samples, double confidence) {
  const double n = static_cast<double>(dof) * samples;
  return {chi2_quantile(0.5 * (1.0 - confidence), n) / samples, chi2_quantile(0.5 * (1.0 + confidence), n) / samples};
}

NeesConsistency nees_consistency(std::span<const double> anees, std::vector<double> values, int dof, int samples,
                                 double confidence) {
  NeesConsistency c;
  c.dof = dof;
  c.samples = samples;
  c.steps = static_cast<int>(anees.size());
  c.confidence = confidence;
  c.chi2_median = chi2_quantile(0.5, dof);
  if (samples <= 0 || anees.empty()) return c;
  const NeesBand band = anees_band(dof, samples, confidence);
  c.band_lo = band.lo;
  c.band_hi = band.hi;
  int in = 0, above = 0, below = 0;
  for (double a : anees) {
    if (a > band.hi) ++above;
    else if (a < band.lo) ++below;
    else ++in;
  }
  const double steps = static_cast<double>(anees.size());
  c.fraction_in_band = in / steps;
  c.fraction_above_band = above / steps;
  c.fraction_below_band = below / steps;
  if (!values.empty()) {
    double sum = 0.0;
    for (double v : values) sum += v;
    c.mean = sum / static_cast<double>(values.size());
    const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
    std::nth_element(values.begin(), mid, values.end());
    c.median = *mid;
  }
  return c;
}

}  // namespace relsafe
