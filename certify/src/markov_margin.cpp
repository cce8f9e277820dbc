#include "relsafe/certify/markov_margin.hpp"

#include <CGAL/Gmpq.h>

#include <cmath>
#include <limits>

#include "exact_polynomial.hpp"
#include "relsafe/verify/exact_rational.hpp"

namespace relsafe::certify {

namespace {

using Q = CGAL::Gmpq;
using exact_polynomial::text;

/// sup P(r > t) over r ≥ 0 with E r = m1, E r² = m2 — verify::worst_case_tail, in exact rationals.
Q worst_case_tail(const Q& m1, const Q& m2, const Q& t, std::string& regime) {
  if (t < m1) {
    regime = "all mass above t";
    return Q(1);
  }
  const Q var = m2 - m1 * m1;
  if (m1 > 0 && t < m2 / m1) {
    regime = "Markov (mean only)";
    return m1 / t;
  }
  if (var == 0) {
    regime = "point mass at E|e|";
    return Q(0);
  }
  regime = "Cantelli (two-point)";
  const Q d = t - m1;
  return var / (var + d * d);
}

}  // namespace

std::optional<MarkovMargin> markov_margin(const ConditionParams<double>& c) {
  const ConditionParams<Q> q = c.cast<Q>([](double x) { return verify::exact_rational(x); });
  const Q wa = q.w * q.alpha;
  if (q.kb < 0 || wa < 0 || q.R < 0 || q.eta <= 0 || q.m1 < 0 || q.m1 * q.m1 > q.m2) return std::nullopt;
  const Q expected = thm6_expected_gamma1(q.m1, q.m2, q);
  if (expected <= 0) return std::nullopt;
  const Q z = Q(2) / q.eta * expected;  // (5.17)
  MarkovMargin m;
  m.expected_gamma1 = text(expected);
  m.z_star = text(z);
  m.markov_bound = text(expected / z);
  // Γ₁(r) = z*: wα r² + (k_b + 4Rwα) r − z* = 0, its root ≥ 0 in doubles (the form without cancellation,
  // r = 2z*/(b + √(b² + 4wα z*))), then moved outward one double at a time until Γ₁ brackets z* exactly.
  const double z_d = CGAL::to_double(z), wa_d = c.w * c.alpha, b = c.kb + 4.0 * c.R * wa_d;
  const double r = 2.0 * z_d / (b + std::sqrt(b * b + 4.0 * wa_d * z_d));
  constexpr double inf = std::numeric_limits<double>::infinity();
  m.r_lo = m.r_hi = std::isfinite(r) ? std::max(r, 0.0) : 0.0;
  while (m.r_lo > 0.0 && thm6_gamma1(verify::exact_rational(m.r_lo), q) > z) m.r_lo = std::nextafter(m.r_lo, -inf);
  while (thm6_gamma1(verify::exact_rational(m.r_hi), q) < z) m.r_hi = std::nextafter(m.r_hi, inf);
  const Q sup = worst_case_tail(q.m1, q.m2, verify::exact_rational(m.r_lo), m.regime);
  m.sup_at_r_lo = text(sup);
  const Q margin = q.eta / Q(2) - sup;
  m.margin_exact = text(margin);
  m.margin = CGAL::to_interval(margin).first + 0.0;
  return m;
}

}  // namespace relsafe::certify
