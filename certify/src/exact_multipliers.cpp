#include "relsafe/certify/exact_multipliers.hpp"

#include <fmt/format.h>

#include <array>
#include <chrono>

#include "relsafe/verify/claim_functions.hpp"
#include "relsafe/verify/exact_rational.hpp"

#include "exact_polynomial.hpp"

namespace relsafe::certify {

namespace {

using namespace exact_polynomial;  // Exponents, Poly, Q, text

/// Total degree of e in the coordinates 2.. (the claim's input coordinates follow the position's two).
int input_degree(const Exponents& e, int first_input) {
  int d = 0;
  for (int i = first_input; i < exact_polynomial::kVars; ++i) d += e[static_cast<std::size_t>(i)];
  return d;
}

}  // namespace

ExactMultiplierCertificate exact_multiplier_certificate(const verify::Claim& claim) {
  ExactMultiplierCertificate out;
  const int n = verify::claim_dimension(claim.id);
  if (n < 2 || n > exact_polynomial::kVars) {
    out.refusal = "refused: not a pointwise claim of 2 to 6 coordinates";
    return out;
  }
  // The position p̂ is the first two coordinates of the claims this method fits; the rest is the input.
  constexpr int kFirstInput = 2;
  try {
    std::array<Poly, exact_polynomial::kVars> x;
    for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = Poly::variable(i);
    const verify::ClaimConstants<Poly> k = claim.constants.cast<Poly>();
    const verify::ClaimValues<Poly> v = verify::evaluate_claim<Poly>(claim.id, k, claim.options, x.data());
    Poly remainder = v.conclusion.lhs - v.conclusion.rhs;
    bool disc = false;
    const Q rho2 = verify::exact_rational(claim.constants.rho_max) * verify::exact_rational(claim.constants.rho_max);
    const Poly disc_slack = x[0] * x[0] + x[1] * x[1] - Poly(rho2);
    for (int i = 0; i < v.num_hypotheses; ++i) {
      const auto& h = v.hypotheses[static_cast<std::size_t>(i)];
      const Poly slack = h.lhs - h.rhs;
      if (h.by_construction) continue;
      const Poly diff = slack - disc_slack;
      if (diff.terms().empty() && !disc) {
        disc = true;
        out.disc_hypothesis = i;
      }
      // the first monomial of the slack that involves the input fixes the multiplier
      for (const auto& [e, c] : slack.terms()) {
        if (input_degree(e, kFirstInput) == 0) continue;
        const Q lambda = remainder.coefficient(e) / c;
        if (lambda < 0) {
          out.refusal = fmt::format("refused: negative multiplier for '{}'", h.name);
          return out;
        }
        if (lambda != 0) {
          remainder -= Poly(lambda) * slack;
          out.multipliers.emplace_back(h.name, text(lambda));
          out.multiplier_hypotheses.push_back(i);
        }
        break;
      }
    }
    for (const auto& [e, c] : remainder.terms())
      if (input_degree(e, kFirstInput) > 0) {
        out.refusal = "refused: the multipliers leave input terms in the remainder";
        return out;
      }
    if (!disc) {
      out.refusal = "refused: no hypothesis |p_hat|^2 <= rho_max^2 bounds the position";
      return out;
    }
    // r = A (x0² + x1²) + B exactly, else refuse
    Exponents xx{}, yy{};
    xx[0] = 2;
    yy[1] = 2;
    const Q A = remainder.coefficient(xx), B = remainder.constant();
    const Poly radial = Poly(A) * (x[0] * x[0] + x[1] * x[1]) + Poly(B);
    if (!(remainder - radial).terms().empty()) {
      out.refusal = "refused: the remainder is not of the form A |p_hat|^2 + B";
      return out;
    }
    out.A = text(A);
    out.B = text(B);
    const Q at_rim = A * rho2 + B;
    const Q max = at_rim > B ? at_rim : B;
    out.remainder_max = text(max);
    if (max > 0) {
      out.refusal = fmt::format("refused: the remainder reaches {} > 0 on D", text(max));
      return out;
    }
    out.applies = true;
  } catch (const exact_polynomial::NotPolynomial&) {
    out.refusal = "refused: the claim's formula is not polynomial in its coordinates";
  }
  return out;
}

ProverResult prove_by_exact_multipliers(const verify::Claim& claim) {
  const auto t0 = std::chrono::steady_clock::now();
  const ExactMultiplierCertificate cert = exact_multiplier_certificate(claim);
  // −max rounded down: a sound lower bound on the margin
  return exact_polynomial::exact_proof_result(
      cert.applies ? std::optional<double>(-CGAL::to_interval(Q(cert.remainder_max)).second + 0.0) : std::nullopt,
      cert.refusal, t0);
}

}  // namespace relsafe::certify
