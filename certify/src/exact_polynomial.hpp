#pragma once
/// @file exact_polynomial.hpp
/// Internal: exact polynomials with GMP rational coefficients, a scalar type the core's templated formulas
/// can be evaluated in, exactly and symbolically (the exact-multiplier and attained-margin proofs).
/// √ and `max` have no polynomial result in general; they are resolved only under explicit rules that
/// the caller proves (SymbolRules): √P is a named symbol s ≥ 0 with s² = P, or the exact root of a
/// rational perfect square; max(a, b) is decided when a − b is a constant or is declared of one sign on
/// the case being proved (up to a rational factor). Anything else throws NotPolynomial (or UndecidedMax, which names the branch).
#include <array>
#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <CGAL/Gmpq.h>

#include "relsafe/certify/prover.hpp"
#include "relsafe/core/scalar.hpp"
#include "relsafe/verify/exact_rational.hpp"

namespace relsafe::certify {
namespace exact_polynomial {

using Q = CGAL::Gmpq;
constexpr int kVars = 8;
using Exponents = std::array<std::uint8_t, kVars>;

/// An operation with no exact polynomial result (√, max of non-constants, division by a non-constant).
struct NotPolynomial : std::domain_error {
  NotPolynomial() : std::domain_error("not a polynomial operation") {}
};

/// A polynomial in up to kVars coordinates with exact rational coefficients.
class Poly {
 public:
  Poly() = default;
  Poly(double x) : Poly(verify::exact_rational(x)) {}  // NOLINT: implicit, so that T(2), T(0) work
  Poly(int x) : Poly(Q(x)) {}                          // NOLINT
  explicit Poly(const Q& c) {
    if (c != 0) terms_[Exponents{}] = c;
  }
  static Poly variable(int i) {
    Poly p;
    Exponents e{};
    e[static_cast<std::size_t>(i)] = 1;
    p.terms_[e] = Q(1);
    return p;
  }
  const std::map<Exponents, Q>& terms() const { return terms_; }
  bool is_zero() const { return terms_.empty(); }
  bool is_constant() const { return terms_.empty() || (terms_.size() == 1 && terms_.begin()->first == Exponents{}); }
  Q constant() const {
    const auto it = terms_.find(Exponents{});
    return it == terms_.end() ? Q(0) : it->second;
  }
  Q coefficient(const Exponents& e) const {
    const auto it = terms_.find(e);
    return it == terms_.end() ? Q(0) : it->second;
  }

  Poly operator-() const {
    Poly p = *this;
    for (auto& [e, c] : p.terms_) c = -c;
    return p;
  }
  Poly& operator+=(const Poly& o) {
    for (const auto& [e, c] : o.terms_) add(e, c);
    return *this;
  }
  Poly& operator-=(const Poly& o) {
    for (const auto& [e, c] : o.terms_) add(e, -c);
    return *this;
  }
  Poly& operator*=(const Poly& o) { return *this = *this * o; }
  Poly& operator/=(const Poly& o) { return *this = *this / o; }
  friend Poly operator+(Poly a, const Poly& b) { return a += b; }
  friend Poly operator-(Poly a, const Poly& b) { return a -= b; }
  friend Poly operator*(const Poly& a, const Poly& b) {
    Poly p;
    for (const auto& [ea, ca] : a.terms_)
      for (const auto& [eb, cb] : b.terms_) {
        Exponents e{};
        for (std::size_t i = 0; i < e.size(); ++i) e[i] = static_cast<std::uint8_t>(ea[i] + eb[i]);
        p.add(e, ca * cb);
      }
    return p;
  }
  friend Poly operator/(const Poly& a, const Poly& b) {
    if (!b.is_constant() || b.constant() == 0) throw NotPolynomial();
    return a * Poly(Q(1) / b.constant());
  }
  // Order is decided for constants only (the formulas compare only in `max` and the circle chart).
  friend bool operator<(const Poly& a, const Poly& b) {
    if (!a.is_constant() || !b.is_constant()) throw NotPolynomial();
    return a.constant() < b.constant();
  }
  friend bool operator>(const Poly& a, const Poly& b) { return b < a; }
  friend bool operator<=(const Poly& a, const Poly& b) { return !(b < a); }
  friend bool operator>=(const Poly& a, const Poly& b) { return !(a < b); }
  friend bool operator==(const Poly& a, const Poly& b) { return (a - b).is_zero(); }

  /// λ with *this = λ·n identically, or 0 when there is none (or n is zero).
  Q ratio_to(const Poly& n) const {
    if (n.is_zero()) return Q(0);
    const auto& [e, c] = *n.terms_.begin();
    const Q lambda = coefficient(e) / c;
    return (*this - Poly(lambda) * n).is_zero() ? lambda : Q(0);
  }

  /// The remainder of this polynomial modulo s² − P for the variable s (every s^k, k ≥ 2, replaced by
  /// s^(k−2)·P until deg_s ≤ 1): equal to the polynomial wherever s² = P.
  Poly reduced(int s, const Poly& P) const {
    Poly out, work = *this;
    while (!work.is_zero()) {
      Poly next;
      for (const auto& [e, c] : work.terms_) {
        if (e[static_cast<std::size_t>(s)] < 2) {
          out.add(e, c);
          continue;
        }
        Exponents lower = e;
        lower[static_cast<std::size_t>(s)] = static_cast<std::uint8_t>(lower[static_cast<std::size_t>(s)] - 2);
        Poly m;
        m.terms_[lower] = c;
        next += m * P;
      }
      work = next;
    }
    return out;
  }

 private:
  void add(const Exponents& e, const Q& c) {
    if (c == 0) return;
    Q& t = terms_[e];
    t += c;
    if (t == 0) terms_.erase(e);
  }
  std::map<Exponents, Q> terms_;
};

/// max(a, b) met with a − b of no known sign: the branch a caller may split the proof on.
struct UndecidedMax : NotPolynomial {
  explicit UndecidedMax(Poly d) : difference(std::move(d)) {}
  Poly difference;  ///< a − b
};

/// What an evaluation may assume; the caller proves it holds wherever it uses the result.
struct SymbolRules {
  std::vector<std::pair<Poly, Poly>> roots;  ///< (P, s): √P is s (s ≥ 0 and s² = P on the case)
  std::vector<Poly> nonnegative;  ///< polynomials ≥ 0 on the case: decide max(a, b) when ±(a − b) is one
};

/// The rules in force for evaluations on this thread (none by default), set by RulesScope.
inline thread_local const SymbolRules* active_rules = nullptr;
class RulesScope {
 public:
  explicit RulesScope(const SymbolRules& r) : previous_(active_rules) { active_rules = &r; }
  ~RulesScope() { active_rules = previous_; }
  RulesScope(const RulesScope&) = delete;
  RulesScope& operator=(const RulesScope&) = delete;

 private:
  const SymbolRules* previous_;
};

/// √q for a non-negative rational whose numerator and denominator are perfect squares.
inline std::optional<Q> exact_root(const Q& q) {
  if (q < 0) return std::nullopt;
  CGAL::Gmpz num = q.numerator(), den = q.denominator();
  if (mpz_perfect_square_p(num.mpz()) == 0 || mpz_perfect_square_p(den.mpz()) == 0) return std::nullopt;
  CGAL::Gmpz rn, rd;
  mpz_sqrt(rn.mpz(), num.mpz());
  mpz_sqrt(rd.mpz(), den.mpz());
  return Q(rn, rd);
}

/// q as "n" or "n/d".
inline std::string text(const Q& q) {
  std::ostringstream os;
  os << q.numerator();
  if (q.denominator() != 1) os << "/" << q.denominator();
  return os.str();
}

/// The result of an exact proof started at t0: proved with `margin` (coverage 1, "complete") when it
/// is set, else unknown with the refusal in stopped_by.
inline ProverResult exact_proof_result(const std::optional<double>& margin, const std::string& refusal,
                                       std::chrono::steady_clock::time_point t0) {
  ProverResult r;
  if (margin) {
    r.status = ProofStatus::proved;
    r.coverage = 1.0;
    r.stopped_by = "complete";
    r.certified_margin = margin;
  } else {
    r.stopped_by = refusal;
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace exact_polynomial
}  // namespace relsafe::certify

namespace relsafe {
template <>
struct ScalarOps<certify::exact_polynomial::Poly> {
  using Poly = certify::exact_polynomial::Poly;
  static Poly sqrt(const Poly& x) {
    using namespace certify::exact_polynomial;
    if (x.is_constant())
      if (const auto r = exact_root(x.constant())) return Poly(*r);
    if (active_rules)
      for (const auto& [radicand, symbol] : active_rules->roots)
        if (x == radicand) return symbol;
    throw NotPolynomial();
  }
  static Poly max(const Poly& a, const Poly& b) {
    using namespace certify::exact_polynomial;
    const Poly d = a - b;
    if (d.is_constant()) return d.constant() < 0 ? b : a;
    if (active_rules)
      for (const Poly& n : active_rules->nonnegative) {
        const Q ratio = d.ratio_to(n);  // d = ratio · n, or 0 when d is no multiple of n
        if (ratio > 0) return a;
        if (ratio < 0) return b;
      }
    throw UndecidedMax(d);
  }
};
}  // namespace relsafe

namespace Eigen {
template <>
struct NumTraits<relsafe::certify::exact_polynomial::Poly>
    : relsafe::DoubleBasedNumTraits<relsafe::certify::exact_polynomial::Poly, 10, 100> {};
}  // namespace Eigen
