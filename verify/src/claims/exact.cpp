// Exact re-check of claims: the templated claim functions instantiated for the exact scalars of
// exact_scalars.hpp (rationals, and algebraic numbers where a square root is needed). All CGAL code of
// the falsifier is here.
#include "relsafe/verify/exact.hpp"

#include <fmt/format.h>

#include <cassert>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "exact_scalars.hpp"
#include "relsafe/verify/exact_rational.hpp"

namespace relsafe::verify {

namespace {

Rational to_rational(const ExactNumber& x) {
  if (x.is_ratio()) return Rational(static_cast<signed long>(x.num), static_cast<unsigned long>(x.den));
  return exact_rational(x.approx);
}

Algebraic to_algebraic(const Rational& q) { return Algebraic(CORE::BigRat(q.mpq())); }

std::string rational_string(const Rational& q) {
  std::ostringstream os;
  os << q.numerator();
  if (q.denominator() != 1) os << "/" << q.denominator();
  return os.str();
}

double to_double(const Rational& q) { return CGAL::to_double(q); }
double to_double(const Algebraic& e) { return e.doubleValue(); }

std::string value_string(const Rational& q) { return rational_string(q); }
/// An algebraic value prints exactly when it equals a double (decided exactly), else as "~decimal".
std::string value_string(const Algebraic& e) {
  const double d = e.doubleValue();
  if (std::isfinite(d) && e == Algebraic(d)) return rational_string(Rational(d));
  return fmt::format("~{:.17g}", d);
}

template <class T>
ClaimConstants<T> exact_constants(const ClaimConstants<double>& k) {
  const ConditionParams<double>& c = k.condition;
  if constexpr (std::is_same_v<T, Algebraic>) {
    auto A = [](double v) { return to_algebraic(exact_rational(v)); };
    return {c.cast<T>(A), A(k.error_radius), A(k.speed_bound), A(k.rho_max), k.share_hold_time, k.activation_range};
  } else {
    auto X = [](double v) { return T(exact_rational(v)); };
    return {c.cast<T>(X), X(k.error_radius), X(k.speed_bound), X(k.rho_max), k.share_hold_time, k.activation_range};
  }
}

/// Claims with the same form and coordinates give the same quantities (only the conditions depend on
/// the family), so the rational quantities of a √-claim are read from its √-free sibling.
ClaimId quantity_surrogate(ClaimId id) {
  switch (id) {
    case ClaimId::prop1_boundary: return ClaimId::cor1_boundary;
    case ClaimId::prop1_everywhere: return ClaimId::cor1_everywhere;
    case ClaimId::prop1_sampled: return ClaimId::cor1_sampled;
    case ClaimId::lipschitz_linear: return ClaimId::lipschitz_squared;
    default: return id;
  }
}

template <class T>
void fill_sides(const ClaimValues<T>& vals, ExactEvaluation& out) {
  out.hypotheses_hold = out.in_domain;
  for (int i = 0; i < vals.num_hypotheses; ++i) {
    const Sides<T>& s = vals.hypotheses[static_cast<std::size_t>(i)];
    ExactSides es{s.name,
                  s.by_construction,
                  value_string(s.lhs),
                  value_string(s.rhs),
                  to_double(s.lhs),
                  to_double(s.rhs),
                  s.by_construction ? bool(s.lhs == s.rhs) : bool(s.lhs <= s.rhs)};
    out.hypotheses_hold = out.hypotheses_hold && es.holds;
    out.hypotheses.push_back(std::move(es));
  }
  const Sides<T>& c = vals.conclusion;
  out.conclusion = {c.name,
                    false,
                    value_string(c.lhs),
                    value_string(c.rhs),
                    to_double(c.lhs),
                    to_double(c.rhs),
                    bool(c.lhs <= c.rhs)};
  const T viol = c.lhs - c.rhs;
  out.violated = bool(viol > T(0));
  out.violation = to_double(viol);
  out.violation_exact = value_string(viol);
}

}  // namespace

ExactNumber ExactNumber::ratio(std::int64_t num, std::int64_t den) {
  if (den == 0) throw std::invalid_argument("ExactNumber::ratio: zero denominator");
  if (den < 0) {
    num = -num;
    den = -den;
  }
  const std::int64_t g = std::gcd(num < 0 ? -num : num, den);
  if (g > 1) {
    num /= g;
    den /= g;
  }
  return {static_cast<double>(num) / static_cast<double>(den), num, den};
}

std::string to_string(const ExactNumber& x) {
  if (x.is_ratio()) return x.den == 1 ? fmt::format("{}", x.num) : fmt::format("{}/{}", x.num, x.den);
  return fmt::format("{}", x.approx);  // fmt prints the shortest round-trip representation
}

std::string decimal_text(double x) { return fmt::format("{:.9g}", x + 0.0); }  // (+ 0.0: no "-0")

std::vector<ExactNumber> exact_numbers(std::span<const double> x) {
  std::vector<ExactNumber> out;
  for (double v : x) out.push_back(ExactNumber::of_double(v));
  return out;
}

std::vector<double> approximations(std::span<const ExactNumber> x) {
  std::vector<double> out;
  for (const auto& v : x) out.push_back(v.approx);
  return out;
}

namespace {
/// Simplest rational in [a, b], 0 ≤ a ≤ b (Stern–Brocot descent by continued fractions).
Rational simplest_nonnegative(const Rational& a, const Rational& b, int depth) {
  CGAL::Gmpz floor_num;
  mpz_fdiv_q(floor_num.mpz(), a.numerator().mpz(), a.denominator().mpz());
  const Rational fl(floor_num);
  if (fl == a) return a;           // a integer: it is the simplest in [a, b]
  if (fl + 1 <= b) return fl + 1;  // an integer in (a, b]
  if (depth > 200) return a;
  // a, b in (fl, fl + 1): fl + 1/y with y the simplest in [1/(b − fl), 1/(a − fl)]
  const Rational y = simplest_nonnegative(Rational(1) / (b - fl), Rational(1) / (a - fl), depth + 1);
  return fl + Rational(1) / y;
}
}  // namespace

ExactNumber simplest_rational_between(double lo, double hi) {
  assert(lo <= hi);
  const Rational a = exact_rational(lo), b = exact_rational(hi);
  Rational s;
  if (a <= 0 && b >= 0) s = 0;
  else if (b < 0) s = -simplest_nonnegative(-b, -a, 0);
  else s = simplest_nonnegative(a, b, 0);
  const auto& n = s.numerator();
  const auto& d = s.denominator();
  if (mpz_fits_slong_p(n.mpz()) && mpz_fits_slong_p(d.mpz()))
    return ExactNumber::ratio(mpz_get_si(n.mpz()), mpz_get_si(d.mpz()));
  return ExactNumber::of_double(lo);
}

ExactEvaluation evaluate_exactly(const Claim& claim, std::span<const ExactNumber> x) {
  assert(static_cast<int>(x.size()) == claim_dimension(claim.id));
  ExactEvaluation out;
  std::vector<Rational> xq;
  for (const auto& v : x) xq.push_back(to_rational(v));
  out.in_domain = true;
  for (std::size_t i = 0; i < xq.size(); ++i) {
    out.in_domain = out.in_domain && exact_rational(claim.variables[i].lo) <= xq[i] &&
                    xq[i] <= exact_rational(claim.variables[i].hi);
    out.coordinates.push_back(rational_string(xq[i]));
  }
  // Quantities in exact rationals (from the √-free sibling when needed).
  {
    const ClaimId qid = quantity_surrogate(claim.id);
    const ClaimValues<Rational> qv =
        evaluate_claim<Rational>(qid, exact_constants<Rational>(claim.constants), claim.options, xq.data());
    for (int q = 0; q < qv.num_quantities; ++q) {
      const auto& p = qv.quantities[static_cast<std::size_t>(q)];
      out.quantities.emplace_back(claim.quantity_names[static_cast<std::size_t>(q)],
                                  fmt::format("({}, {})", rational_string(p(0)), rational_string(p(1))));
      out.quantities_decimal.emplace_back(
          claim.quantity_names[static_cast<std::size_t>(q)],
          fmt::format("({}, {})", decimal_text(to_double(p(0))), decimal_text(to_double(p(1)))));
    }
  }
  if (claim_needs_sqrt(claim.id)) {
    out.algebraic = true;
    std::vector<Algebraic> xa;
    for (const auto& q : xq) xa.push_back(to_algebraic(q));
    const ClaimValues<Algebraic> vals =
        evaluate_claim<Algebraic>(claim.id, exact_constants<Algebraic>(claim.constants), claim.options, xa.data());
    fill_sides(vals, out);
  } else {
    const ClaimValues<Rational> vals =
        evaluate_claim<Rational>(claim.id, exact_constants<Rational>(claim.constants), claim.options, xq.data());
    fill_sides(vals, out);
  }
  return out;
}

ExactEvaluation evaluate_exactly(const Claim& claim, std::span<const double> x) {
  const std::vector<ExactNumber> ex = exact_numbers(x);
  return evaluate_exactly(claim, ex);
}

ExactTwoPointTail exact_two_point_tail(const ConditionParams<double>& c, double m1_d, double m2_d, double b_d,
                                       double bound_d) {
  ExactTwoPointTail out;
  const ConditionParams<Rational> cq = c.cast<Rational>(exact_rational);
  const Rational m1 = exact_rational(m1_d), m2 = exact_rational(m2_d), b = exact_rational(b_d),
                 bound = exact_rational(bound_d);
  const Rational z = Rational(2) / cq.eta * thm6_expected_gamma1(m1, m2, cq);  // smallest z admitted by (5.17)
  // r ∈ {a, b}, P(r = b) = q: E r = m1 and E r² = m2 give a = m1 − σ²/(b − m1), q = (m1 − a)/(b − a).
  const Rational var = m2 - m1 * m1;
  if (!(b > m1)) return out;
  const Rational a = m1 - var / (b - m1);
  if (!(a >= 0 && a < b)) return out;
  const Rational q = (m1 - a) / (b - a);
  if (!(q >= 0 && q <= 1)) return out;
  assert((Rational(1) - q) * a + q * b == m1 && (Rational(1) - q) * a * a + q * b * b == m2);
  out.valid = true;
  out.a = rational_string(a);
  out.q = rational_string(q);
  out.a_approx = to_double(a);
  out.q_approx = to_double(q);
  Rational prob(0);
  if (thm6_gamma1(b, cq) > z) prob += q;
  if (thm6_gamma1(a, cq) > z) prob += Rational(1) - q;
  out.probability = rational_string(prob);
  out.probability_approx = to_double(prob);
  out.exceeds_bound = prob > bound;
  return out;
}

}  // namespace relsafe::verify
