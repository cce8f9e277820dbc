#pragma once
/// @file exact_multipliers.hpp
/// An exact proof for claims whose conclusion is, identically, a non-negative combination of their
/// hypotheses plus a remainder in the position alone — claims that interval branch and bound cannot
/// close when they are true with no margin (thm5_decay.decrease: the condition is built so that the
/// derivative step holds with equality). The claim's own templated function (verify's
/// claim_functions.hpp) is evaluated over exact polynomials in its coordinates, with GMP rational
/// coefficients (the constants' exact binary values, as in the exact re-check):
///   1. for each hypothesis, a multiplier λ ≥ 0 is read off its first monomial in the input coordinates
///      (those after the first two) and the remainder r = (conclusion.lhs − conclusion.rhs) −
///      Σ λ_i (hyp_i.lhs − hyp_i.rhs) is formed exactly; the method refuses unless r is free of every
///      input coordinate (any λ ≥ 0 on any hypothesis is sound);
///   2. r must be A‖p̂‖² + B in the first two coordinates p̂, and a hypothesis must be exactly ‖p̂‖² ≤ ρ²; then, for every point of the
///      claim's domain that satisfies the hypotheses, violation = r + Σ λ_i slack_i ≤ r ≤ max(B, Aρ² + B).
/// The claim is proved when max(B, Aρ² + B) ≤ 0 (exactly); the certified margin is its negation
/// (rounded down). Anything else — a non-polynomial operation (√, max, a division by a coordinate), a
/// negative multiplier, a remainder with input terms or of another shape, a positive maximum — is a
/// refusal (`unknown`), never a verdict on the claim. docs/certify.md has the soundness argument.
#include "relsafe/certify/prover.hpp"

namespace relsafe::certify {

/// The exact-multiplier proof of `claim` (any pointwise claim; refuses those it does not fit).
/// proved: certified_margin set, coverage 1, stopped_by "complete". Otherwise unknown, with the reason
/// in stopped_by ("refused: ...").
ProverResult prove_by_exact_multipliers(const verify::Claim& claim);

/// The multipliers and the remainder's maximum of the last step, for reports and tests.
struct ExactMultiplierCertificate {
  std::vector<std::pair<std::string, std::string>> multipliers;  ///< hypothesis name → λ (exact)
  std::vector<int> multiplier_hypotheses;                        ///< the index of each multiplier's hypothesis
  int disc_hypothesis = -1;                                      ///< the index of the hypothesis ‖p̂‖² ≤ ρ²
  std::string A, B;                                              ///< the remainder A‖p̂‖² + B, exact
  std::string remainder_max;                                     ///< max(B, Aρ² + B), exact
  bool applies = false;
  std::string refusal;
};
ExactMultiplierCertificate exact_multiplier_certificate(const verify::Claim& claim);

}  // namespace relsafe::certify
