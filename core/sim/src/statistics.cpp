#include "relsafe/sim/statistics.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>

namespace relsafe {

std::size_t quantile_rank(std::size_t n, double q) {
  if (!(q >= 0.0 && q <= 1.0)) throw std::invalid_argument("quantile: need 0 <= q <= 1");
  if (n == 0) return 0;
  const double k = std::ceil(q * static_cast<double>(n));
  return static_cast<std::size_t>(std::clamp(k, 1.0, static_cast<double>(n))) - 1;
}

double quantile(std::span<double> values, double q) {
  const std::size_t k = quantile_rank(values.size(), q);
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

double RunningStats::rms() const { return std::sqrt(mean_square()); }

// ---- QuantileSketch ----------------------------------------------------------------------------

namespace {

constexpr int kBinades = 128;  // magnitudes 2^-64 .. 2^64
constexpr int kMinExponent = -64;
constexpr int kSubBits = 8;  // 256 buckets per binade
constexpr int kPerSign = kBinades << kSubBits;
// Layout of the histogram, in increasing value: [0] negative overflow, [1, kPerSign] negative
// magnitudes from the largest bucket down, [kPerSign + 1] |x| < 2^-64, then the positive magnitudes
// upwards, then [2 kPerSign + 2] positive overflow.
constexpr std::size_t kZeroBucket = kPerSign + 1;
constexpr std::size_t kBuckets = 2 * kPerSign + 3;

/// Bucket of |x| within one sign: −1 below 2^-64, kPerSign at or above 2^64 (and ±inf).
int magnitude_bucket(double x) {
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(std::abs(x));
  const int exponent = static_cast<int>(bits >> 52) - 1023;
  if (exponent < kMinExponent) return -1;  // also zero and subnormals
  if (exponent >= kMinExponent + kBinades) return kPerSign;
  const int sub = static_cast<int>((bits >> (52 - kSubBits)) & ((1u << kSubBits) - 1));
  return ((exponent - kMinExponent) << kSubBits) + sub;
}

std::size_t bucket_of(double x) {
  const int m = magnitude_bucket(x);
  if (m < 0) return kZeroBucket;
  if (x > 0) return kZeroBucket + 1 + static_cast<std::size_t>(m);
  return static_cast<std::size_t>(kPerSign - m);
}

/// Upper edge of a magnitude bucket: 2^e (1 + (sub + 1)/256).
double magnitude_upper(int m) {
  const int exponent = (m >> kSubBits) + kMinExponent, sub = m & ((1 << kSubBits) - 1);
  return std::ldexp(1.0 + static_cast<double>(sub + 1) / (1 << kSubBits), exponent);
}
double magnitude_lower(int m) {
  const int exponent = (m >> kSubBits) + kMinExponent, sub = m & ((1 << kSubBits) - 1);
  return std::ldexp(1.0 + static_cast<double>(sub) / (1 << kSubBits), exponent);
}

}  // namespace

void QuantileSketch::add(double x) {
  if (std::isnan(x)) return;
  ++n_;
  min_ = std::min(min_, x);
  max_ = std::max(max_, x);
  if (buckets_.empty() && values_.size() == kExactCapacity) to_histogram();
  if (!buckets_.empty()) {
    count_in_histogram(x);
    return;
  }
  values_.push_back(x);
}

void QuantileSketch::count_in_histogram(double x) { ++buckets_[bucket_of(x)]; }

void QuantileSketch::to_histogram() {
  buckets_.assign(kBuckets, 0);
  for (double x : values_) count_in_histogram(x);
  std::vector<double>().swap(values_);
}

double QuantileSketch::quantile(double q) {
  const std::size_t k = quantile_rank(static_cast<std::size_t>(n_), q);
  if (n_ == 0) return std::numeric_limits<double>::quiet_NaN();
  if (buckets_.empty()) return relsafe::quantile(values_, q);
  std::uint64_t seen = 0;
  std::size_t b = 0;
  for (; b < kBuckets; ++b) {
    seen += buckets_[b];
    if (seen > k) break;
  }
  double upper = 0.0;
  if (b == 0) upper = -std::ldexp(1.0, kMinExponent + kBinades);
  else if (b < kZeroBucket) upper = -magnitude_lower(kPerSign - static_cast<int>(b));
  else if (b == kZeroBucket) upper = 0.0;
  else if (b < kBuckets - 1) upper = magnitude_upper(static_cast<int>(b - kZeroBucket - 1));
  else upper = max_;
  return std::clamp(upper, min_, max_);
}

// ---- χ² ------------------------------------------------------------------------------------------

double regularized_gamma_p(double a, double x) {
  if (!(a > 0.0) || x < 0.0) throw std::invalid_argument("regularized_gamma_p: need a > 0, x >= 0");
  if (x == 0.0) return 0.0;
  const double gln = std::lgamma(a);
  // Both expansions need O(√a) terms near x ≈ a; the cap allows a up to about 1e12.
  constexpr int kMaxTerms = 10'000'000;
  if (x < a + 1.0) {  // series: γ(a,x) = e^{-x} x^a Σ x^n / (a(a+1)…(a+n))
    double ap = a, sum = 1.0 / a, del = sum;
    for (int n = 0; n < kMaxTerms; ++n) {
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
  for (int i = 1; i < kMaxTerms; ++i) {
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

namespace {

/// P(X >= k) for X ~ Bin(n, p), summed in log space from the terms' largest.
double binomial_upper_tail(std::int64_t k, std::int64_t n, double p) {
  if (k <= 0) return 1.0;
  if (k > n) return 0.0;
  if (p <= 0.0) return 0.0;
  if (p >= 1.0) return 1.0;
  const double nd = static_cast<double>(n), lp = std::log(p), lq = std::log1p(-p);
  const auto log_term = [&](std::int64_t j) {
    const double jd = static_cast<double>(j);
    return std::lgamma(nd + 1) - std::lgamma(jd + 1) - std::lgamma(nd - jd + 1) + jd * lp + (nd - jd) * lq;
  };
  double top = -std::numeric_limits<double>::infinity();
  for (std::int64_t j = k; j <= n; ++j) top = std::max(top, log_term(j));
  double sum = 0.0;
  for (std::int64_t j = k; j <= n; ++j) sum += std::exp(log_term(j) - top);
  return std::min(1.0, std::exp(top) * sum);
}

/// The p in [0, 1] where the increasing function f(p) crosses `target`, by bisection.
template <class F>
double bisect_increasing(F f, double target) {
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200 && hi - lo > 1e-14; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) < target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

ProportionInterval binomial_interval(std::int64_t k, std::int64_t n, double confidence, BinomialIntervalMethod method) {
  if (n < 1 || k < 0 || k > n || !(confidence > 0.0 && confidence < 1.0))
    throw std::invalid_argument("binomial_interval: need 0 <= k <= n, n >= 1, 0 < confidence < 1");
  const double tail = 0.5 * (1.0 - confidence);
  if (method == BinomialIntervalMethod::wilson) {
    const double z2 = chi2_quantile(confidence, 1.0), z = std::sqrt(z2);
    const double kd = static_cast<double>(k), nd = static_cast<double>(n);
    const double centre = kd + 0.5 * z2, half = z * std::sqrt(kd * (nd - kd) / nd + 0.25 * z2);
    // k = 0 and k = n put an end exactly at 0 or 1 (the formula would leave a rounding residue there)
    return {k == 0 ? 0.0 : std::max(0.0, (centre - half) / (nd + z2)),
            k == n ? 1.0 : std::min(1.0, (centre + half) / (nd + z2))};
  }
  ProportionInterval out;
  // P(X >= k | p) increases with p; P(X <= k | p) = 1 − P(X >= k + 1 | p) decreases.
  if (k > 0) out.lo = bisect_increasing([&](double p) { return binomial_upper_tail(k, n, p); }, tail);
  if (k < n) out.hi = bisect_increasing([&](double p) { return binomial_upper_tail(k + 1, n, p); }, 1.0 - tail);
  return out;
}

NeesBand anees_band(int dof, std::int64_t samples, double confidence) {
  if (dof < 1 || samples < 1 || !(confidence > 0.0 && confidence < 1.0))
    throw std::invalid_argument("anees_band: need dof >= 1, samples >= 1, 0 < confidence < 1");
  const double m = static_cast<double>(samples), n = static_cast<double>(dof) * m;
  return {chi2_quantile(0.5 * (1.0 - confidence), n) / m, chi2_quantile(0.5 * (1.0 + confidence), n) / m};
}

}  // namespace relsafe
