#pragma once
// Internal: the exact number types the templated formulas are re-checked in, and their ScalarOps.
// Rational = CGAL::Gmpq (GMP's mpq; what CGAL::Exact_rational is when CGAL is built without gmpxx);
// Algebraic = CORE::Expr (the FT of CGAL's exact kernel with square roots; comparisons decided exactly).
// Used by exact.cpp and by the scalar-conformance tests (tests/certify/family_conformance_test.cpp).
#include <CGAL/Exact_predicates_exact_constructions_kernel_with_sqrt.h>
#include <CGAL/Gmpq.h>

#include <stdexcept>
#include <type_traits>

#include "relsafe/core/scalar.hpp"

namespace relsafe::verify {
using Rational = CGAL::Gmpq;
using Algebraic = CGAL::Exact_predicates_exact_constructions_kernel_with_sqrt::FT;  // CORE::Expr
static_assert(std::is_same_v<Algebraic, CORE::Expr>);
}  // namespace relsafe::verify

namespace relsafe {
/// Exact rationals have no square root: a claim that needs one is evaluated in Algebraic instead
/// (claim_needs_sqrt). Reaching this is a programming error.
template <>
struct ScalarOps<verify::Rational> {
  static verify::Rational sqrt(const verify::Rational&) {
    throw std::logic_error("relsafe::verify: sqrt of an exact rational; evaluate this claim in CORE::Expr");
  }
  static verify::Rational max(const verify::Rational& a, const verify::Rational& b) { return a < b ? b : a; }
};
/// CORE::Expr: exact √ (an algebraic number; comparisons are decided exactly by CORE's root bounds).
template <>
struct ScalarOps<verify::Algebraic> {
  static verify::Algebraic sqrt(const verify::Algebraic& x) { return CORE::sqrt(x); }
  static verify::Algebraic max(const verify::Algebraic& a, const verify::Algebraic& b) { return a < b ? b : a; }
};
}  // namespace relsafe
