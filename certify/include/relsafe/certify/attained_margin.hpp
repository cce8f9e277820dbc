#pragma once
/// @file attained_margin.hpp
/// Exact proofs for claims that are true with their margin attained — the worst case sits on the bound,
/// so interval branch and bound, which needs a strictly positive margin on every box, cannot close them.
/// Each method evaluates the claim's own templated functions (verify's claim_functions.hpp, built on the
/// core's h and half-planes) over exact polynomials with GMP rational coefficients, resolves a square root
/// only as a named symbol s ≥ 0 with s² = radicand and a `max` only by splitting the proof on the sign of
/// its branch, and checks every identity it relies on exactly. Anything that does not match is a refusal
/// (`unknown`), never a verdict. docs/certify.md has the arguments.
///
///   - "difference quotient" (lipschitz.linear): h(p) − h(q) = (p − q)ᵀg with g = ∇h((p + q)/2) holds
///     identically; |h(p) − h(q)| ≤ ‖p − q‖‖g‖ (Cauchy–Schwarz); ‖g‖² ≤ γ_h² on D × D by multipliers on
///     the disc hypotheses and a diagonally dominant, negative semidefinite remainder.
///   - "shrunk norm" (an everywhere claim whose condition's half-plane has a = p̂, e.g. prop1.everywhere):
///     v eliminated with multiplier 1 (aᵀ_conclusion − aᵀ_condition = e identically, so
///     violation ≤ G = b_condition + r k_b − b_conclusion), then G ≤ 0 on each branch of the condition's
///     `max`: a negative semidefinite quadratic, or the reverse-triangle certificate
///     r n G = W(−‖n e + r p̂‖² + n(n − r)(‖e‖² − r²)) modulo n² = ‖p̂‖², on the branch n = ‖p̂‖ ≥ r.
#include <string>
#include <vector>

#include "relsafe/certify/prover.hpp"

namespace relsafe::certify {

struct AttainedMarginCertificate {
  bool applies = false;
  std::string method;              ///< "difference quotient", "shrunk norm"
  std::vector<std::string> steps;  ///< each step of the argument with its exact numbers
  std::string refusal;             ///< why the method does not apply (when !applies)
  // The argument's exact data, for the proof file (proof_export.cpp); each number "n" or "n/d".
  struct Multiplier {
    int hypothesis = -1;  ///< the claim's hypothesis (its index) the multiplier is on
    std::string name, lambda;
  };
  /// difference quotient: |g|² − γ_h² − Σ λ_i slack_i = xᵀAx + constant, A diagonally dominant, diagonal ≤ 0.
  std::vector<Multiplier> multipliers;
  std::string constant;
  /// shrunk norm: one per case of the condition's max, depth first, the branch a ≤ b first.
  struct Case {
    std::string branch;  ///< the branch in words ("everywhere" when there is no max)
    std::string bound;   ///< "quadratic" (lambda on |e|² ≤ r², constant) or "reverse-triangle" (W)
    std::string lambda, constant, W;
  };
  std::vector<Case> cases;
};

/// The attained-margin proof of `claim`, or the reason it does not apply.
AttainedMarginCertificate attained_margin_certificate(const verify::Claim& claim);

/// proved (margin 0: the bound is attained, coverage 1, stopped_by "complete") or unknown with the
/// refusal in stopped_by.
ProverResult prove_attained_margin(const verify::Claim& claim);

}  // namespace relsafe::certify
