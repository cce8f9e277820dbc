#pragma once
/// @file rational_polynomial.hpp
/// Internal to the checker: polynomials in up to kVars coordinates with exact GMP rational coefficients
/// (mpq), a scalar the claims' templated formulas evaluate in symbolically — the exact-multiplier and
/// attained-margin proofs' identities are checked in it. Only the field operations with a polynomial result
/// exist: a division by a non-constant or a comparison of non-constants throws NotPolynomial; √ is exact for a
/// rational perfect square, else the symbol the active SymbolRules name for its radicand; max is decided for a
/// constant difference, or one the rules give a sign, else it throws UndecidedMax (the case split).
#include <gmpxx.h>

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

#include "relsafe/core/scalar.hpp"

namespace relsafe::proofcheck {

struct NotPolynomial : std::domain_error {
  NotPolynomial() : std::domain_error("the claim's formula is not polynomial in its coordinates") {}
};

class RationalPolynomial {
 public:
  static constexpr int kVars = 8;
  using Exponents = std::array<std::uint8_t, kVars>;

  RationalPolynomial() = default;
  RationalPolynomial(double x) : RationalPolynomial(mpq_class(x)) {}  // NOLINT: T(2) in the formulas; exact
  RationalPolynomial(int x) : RationalPolynomial(mpq_class(x)) {}     // NOLINT
  explicit RationalPolynomial(const mpq_class& c) {
    if (sgn(c) != 0) terms_[Exponents{}] = c;
  }
  static RationalPolynomial variable(int i) {
    RationalPolynomial p;
    Exponents e{};
    e.at(static_cast<std::size_t>(i)) = 1;
    p.terms_[e] = 1;
    return p;
  }
  const std::map<Exponents, mpq_class>& terms() const { return terms_; }
  bool is_zero() const { return terms_.empty(); }
  bool is_constant() const { return terms_.empty() || (terms_.size() == 1 && terms_.begin()->first == Exponents{}); }
  mpq_class constant() const {
    const auto it = terms_.find(Exponents{});
    return it == terms_.end() ? mpq_class(0) : it->second;
  }

  RationalPolynomial operator-() const {
    RationalPolynomial p = *this;
    for (auto& [e, c] : p.terms_) c = -c;
    return p;
  }
  RationalPolynomial& operator+=(const RationalPolynomial& o) {
    for (const auto& [e, c] : o.terms_) add(e, c);
    return *this;
  }
  RationalPolynomial& operator-=(const RationalPolynomial& o) {
    for (const auto& [e, c] : o.terms_) add(e, -c);
    return *this;
  }
  RationalPolynomial& operator*=(const RationalPolynomial& o) { return *this = *this * o; }
  RationalPolynomial& operator/=(const RationalPolynomial& o) { return *this = *this / o; }
  friend RationalPolynomial operator+(RationalPolynomial a, const RationalPolynomial& b) { return a += b; }
  friend RationalPolynomial operator-(RationalPolynomial a, const RationalPolynomial& b) { return a -= b; }
  friend RationalPolynomial operator*(const RationalPolynomial& a, const RationalPolynomial& b) {
    RationalPolynomial p;
    for (const auto& [ea, ca] : a.terms_)
      for (const auto& [eb, cb] : b.terms_) {
        Exponents e{};
        for (std::size_t i = 0; i < e.size(); ++i) {
          if (ea[i] + eb[i] > 255) throw NotPolynomial();
          e[i] = static_cast<std::uint8_t>(ea[i] + eb[i]);
        }
        p.add(e, mpq_class(ca * cb));
      }
    return p;
  }
  friend RationalPolynomial operator/(const RationalPolynomial& a, const RationalPolynomial& b) {
    if (!b.is_constant() || sgn(b.constant()) == 0) throw NotPolynomial();
    return a * RationalPolynomial(mpq_class(1 / b.constant()));
  }
  /// Order is decided for constants only.
  friend bool operator<(const RationalPolynomial& a, const RationalPolynomial& b) {
    if (!a.is_constant() || !b.is_constant()) throw NotPolynomial();
    return a.constant() < b.constant();
  }
  friend bool operator>(const RationalPolynomial& a, const RationalPolynomial& b) { return b < a; }
  friend bool operator<=(const RationalPolynomial& a, const RationalPolynomial& b) { return !(b < a); }
  friend bool operator>=(const RationalPolynomial& a, const RationalPolynomial& b) { return !(a < b); }
  friend bool operator==(const RationalPolynomial& a, const RationalPolynomial& b) { return (a - b).is_zero(); }

  mpq_class coefficient(const Exponents& e) const {
    const auto it = terms_.find(e);
    return it == terms_.end() ? mpq_class(0) : it->second;
  }
  /// λ with *this = λ·n identically, or 0 when there is none (or n is zero).
  mpq_class ratio_to(const RationalPolynomial& n) const {
    if (n.is_zero()) return 0;
    const auto& [e, c] = *n.terms_.begin();
    const mpq_class lambda = coefficient(e) / c;
    return (*this - RationalPolynomial(lambda) * n).is_zero() ? lambda : mpq_class(0);
  }
  /// The remainder modulo s² − P for the variable s (each s^k, k ≥ 2, replaced by s^(k−2)·P until deg_s ≤ 1):
  /// equal to this polynomial wherever s² = P.
  RationalPolynomial reduced(int s, const RationalPolynomial& P) const {
    const auto u = static_cast<std::size_t>(s);
    RationalPolynomial out, work = *this;
    while (!work.is_zero()) {
      RationalPolynomial next;
      for (const auto& [e, c] : work.terms_) {
        if (e[u] < 2) {
          out.add(e, c);
          continue;
        }
        RationalPolynomial m;
        Exponents lower = e;
        lower[u] = static_cast<std::uint8_t>(lower[u] - 2);
        m.terms_[lower] = c;
        next += m * P;
      }
      work = next;
    }
    return out;
  }

 private:
  void add(const Exponents& e, const mpq_class& c) {
    if (sgn(c) == 0) return;
    mpq_class& t = terms_[e];
    t += c;
    if (sgn(t) == 0) terms_.erase(e);
  }
  std::map<Exponents, mpq_class> terms_;
};

/// max(a, b) met with a − b of no sign the rules decide: the case split the proof must make.
struct UndecidedMax : NotPolynomial {
  explicit UndecidedMax(RationalPolynomial d) : difference(std::move(d)) {}
  RationalPolynomial difference;  ///< a − b
};

/// What an evaluation may assume on the case being checked (the checker verifies each use): √P is the symbol s
/// (s ≥ 0, s² = P), and each polynomial of `nonnegative` is ≥ 0 (decides max(a, b) when a − b is a multiple).
struct SymbolRules {
  std::vector<std::pair<RationalPolynomial, RationalPolynomial>> roots;  ///< (P, s)
  std::vector<RationalPolynomial> nonnegative;
};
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

}  // namespace relsafe::proofcheck

namespace relsafe {
template <>
struct ScalarOps<proofcheck::RationalPolynomial> {
  using P = proofcheck::RationalPolynomial;
  /// √ of a constant whose numerator and denominator are perfect squares, exactly.
  static P sqrt(const P& x) {
    if (!x.is_constant()) {
      if (proofcheck::active_rules)
        for (const auto& [radicand, symbol] : proofcheck::active_rules->roots)
          if (x == radicand) return symbol;
      throw proofcheck::NotPolynomial();
    }
    const mpq_class q = x.constant();
    if (sgn(q) < 0 || mpz_perfect_square_p(q.get_num_mpz_t()) == 0 || mpz_perfect_square_p(q.get_den_mpz_t()) == 0)
      throw proofcheck::NotPolynomial();
    mpz_class num, den;
    mpz_sqrt(num.get_mpz_t(), q.get_num_mpz_t());
    mpz_sqrt(den.get_mpz_t(), q.get_den_mpz_t());
    return P(mpq_class(num, den));
  }
  static P max(const P& a, const P& b) {
    const P d = a - b;
    if (d.is_constant()) return sgn(d.constant()) < 0 ? b : a;
    if (proofcheck::active_rules)
      for (const P& n : proofcheck::active_rules->nonnegative) {
        const mpq_class ratio = d.ratio_to(n);  // d = ratio · n, or 0 when d is no multiple of n
        if (sgn(ratio) > 0) return a;
        if (sgn(ratio) < 0) return b;
      }
    throw proofcheck::UndecidedMax(d);
  }
};
}  // namespace relsafe

namespace Eigen {
template <>
struct NumTraits<relsafe::proofcheck::RationalPolynomial>
    : relsafe::DoubleBasedNumTraits<relsafe::proofcheck::RationalPolynomial, 10, 100> {};
}  // namespace Eigen
