#include "relsafe/certify/assumptions.hpp"

#include <CGAL/Gmpq.h>

#include "exact_polynomial.hpp"
#include "relsafe/verify/exact_rational.hpp"
#include <fmt/format.h>

#include <cctype>
#include <sstream>
#include <stdexcept>

namespace relsafe::certify {
namespace {

using Rational = CGAL::Gmpq;
using verify::exact_rational;

using exact_polynomial::text;  // q as "n" or "n/d"

Rational decimal_rational(const std::string& s) {
  std::size_t i = 0;
  bool negative = false;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) negative = s[i++] == '-';
  std::string digits;
  long exponent = 0;
  bool any = false, point = false;
  for (; i < s.size(); ++i) {
    const char ch = s[i];
    if (std::isdigit(static_cast<unsigned char>(ch))) {
      digits += ch;
      any = true;
      if (point) --exponent;
    } else if (ch == '.' && !point) {
      point = true;
    } else {
      break;
    }
  }
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    std::size_t used = 0;
    try {
      exponent += std::stol(s.substr(i + 1), &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || i + 1 + used != s.size()) throw std::invalid_argument("not a decimal literal: '" + s + "'");
    i = s.size();
  }
  if (!any || i != s.size() || exponent > 400 || exponent < -400)
    throw std::invalid_argument("not a decimal literal: '" + s + "'");
  Rational q(digits, 10);  // the digits as an integer
  Rational ten(10);
  for (long e = 0; e < std::labs(exponent); ++e) q = exponent > 0 ? q * ten : q / ten;
  return negative ? -q : q;
}

}  // namespace

std::string exact_decimal(const std::string& literal) { return text(decimal_rational(literal)); }

AssumptionResult check_kb_ball(const ParameterSet& ps) {
  AssumptionResult r;
  r.statement =
      "U_ad lies inside the kb ball (Assumption 1): every v in the box inputs.v_box has |v| <= kb; "
      "the box is the convex hull of its corners, so the corners decide it";
  const Rational kb(ps.kb);
  const Rational kb2 = kb * kb;
  const auto& box = ps.limits.v;
  Rational worst(0);
  std::string worst_corner;
  r.holds = true;
  r.kb = text(kb);
  r.kb2 = text(kb2);
  r.v_box = {{{text(exact_rational(box.lo(0))), text(exact_rational(box.hi(0)))},
              {text(exact_rational(box.lo(1))), text(exact_rational(box.hi(1)))}}};
  for (double x : {box.lo(0), box.hi(0)})
    for (double y : {box.lo(1), box.hi(1)}) {
      const Rational n2 = exact_rational(x) * exact_rational(x) + exact_rational(y) * exact_rational(y);
      r.corners.push_back({text(exact_rational(x)), text(exact_rational(y)), text(n2)});
      const std::string corner = fmt::format("({}, {})", x, y);
      if (n2 > worst || worst_corner.empty()) {
        worst = n2;
        worst_corner = corner;
      }
      if (n2 > kb2) {
        r.holds = false;
        r.witness.emplace_back("corner", corner);
        r.witness.emplace_back("|v|^2", text(n2));
        r.witness.emplace_back("kb^2", text(kb2));
      }
    }
  r.margin = (kb2 - worst).to_double();
  r.margin_exact = text(kb2 - worst);
  r.evidence = fmt::format(
      "largest corner |v|^2 = {:.17g} at {} {} kb^2 = {:.17g} (compared exactly, in the rationals "
      "of the file's doubles)",
      worst.to_double(), worst_corner, worst <= kb2 ? "<=" : ">", kb2.to_double());
  return r;
}

AssumptionResult check_weights(const ParameterSet& ps) {
  AssumptionResult r;
  r.statement = "the shares of the two robots sum to one: w1 + w2 = 1 (Corollary 1, Propositions 1-2, Theorems 5-6)";
  Rational w1, w2;
  std::string how = "the decimals as written";
  try {
    w1 = decimal_rational(ps.w_text[0]);
    w2 = decimal_rational(ps.w_text[1]);
  } catch (const std::invalid_argument&) {
    w1 = exact_rational(ps.w[0]);
    w2 = exact_rational(ps.w[1]);
    how = "the exact values of the doubles";
  }
  const Rational sum = w1 + w2;
  r.holds = sum == Rational(1);
  const Rational gap = sum - Rational(1);
  r.margin = -std::abs(gap.to_double()) + 0.0;
  r.w1 = text(w1);
  r.w2 = text(w2);
  r.sum = text(sum);
  r.read_as = how;
  r.margin_exact = text(gap < 0 ? gap : Rational(-gap));
  r.evidence = fmt::format("w1 + w2 = {} + {} = {} ({}, exactly)", text(w1), text(w2), text(sum), how);
  if (!r.holds) r.witness = {{"w1", text(w1)}, {"w2", text(w2)}, {"w1 + w2", text(sum)}};
  return r;
}

}  // namespace relsafe::certify
