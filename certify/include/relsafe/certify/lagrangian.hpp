#pragma once
/// @file lagrangian.hpp
/// The family claims (`<family>.boundary`, `<family>.everywhere`) are linear in the velocity v
/// (verify::ClaimInInput): F admits v at p̂ iff a_Fᵀv ≤ b_F, and the conclusion is a_cᵀv ≤ b_c. The
/// prover eliminates v by weak duality: for every λ ≥ 0 and every v in V = U_ad ∩ {‖v‖ ≤ k_b} that F
/// admits,
///     a_cᵀv = (a_c − λ a_F)ᵀv + λ a_Fᵀv ≤ σ_V(a_c − λ a_F) + λ b_F,   σ_V(q) ≤ min(σ_box(q), k_b‖q‖),
/// with σ the support function (σ_box(q) = Σᵢ max(qᵢ loᵢ, qᵢ hiᵢ)). So the claim holds at a position
/// (c or p̂, and e) when  λ b_F + min(σ_box, k_b‖·‖)(a_c − λ a_F) ≤ b_c  for one λ ≥ 0. The branch and
/// bound then runs over the position coordinates only (3 or 4 instead of 5 or 6); λ is chosen per box at
/// its midpoint (in double: any λ ≥ 0 is sound, a good one decides more boxes) and the inequality is
/// checked on the box in interval arithmetic. The dual bound can be loose, so this prover proves or
/// gives up: it never reports a counterexample.
#include <vector>

#include "relsafe/certify/claim_symmetry.hpp"
#include "relsafe/certify/prover.hpp"
#include "relsafe/verify/claims.hpp"

namespace relsafe::certify {

/// `<family>.boundary` and `<family>.everywhere`.
bool is_linear_in_input(verify::ClaimId id);

/// The duality prover (proved or unknown only). With `symmetry` = square the claim gets the wedge's hypothesis
/// (claim_symmetry.hpp, add_symmetry_hypothesis); the caller reduces the claim's domain.
ProverResult prove_by_duality(const verify::Claim& claim, const ProverOptions& opt = {},
                              ClaimSymmetry symmetry = ClaimSymmetry::none);

/// Candidate maximizers of a_cᵀv over {v ∈ U_ad : ‖v‖ ≤ k_b, a_Fᵀv ≤ b_F}: where two of its boundary's lines and
/// circle meet, the box's corners and k_b a_c/‖a_c‖, each moved into the box and the ball and slightly to the
/// admitted side (not all of them are in the region: a caller checks them).
std::vector<Vec2> velocity_vertices(const Vec2& a_f, double b_f, const VelocityBox& box, double kb, const Vec2& a_c);

/// A sound lower bound of the family claim's violation at some point (y, v) — y its position coordinates, v
/// the best of velocity_vertices — at which the claim's hypotheses and those of the duality prover's claim
/// (with `symmetry`'s) certainly hold, evaluated in intervals; −∞ when no candidate qualifies. By weak duality
/// every enclosure of the dual conclusion on a box containing y is at least this value, whatever λ ≥ 0
/// (ProverOptions::fall_back_to_zero_margin uses it: a larger value than −m means margin m is out of reach).
double attained_violation(const verify::Claim& claim, ClaimSymmetry symmetry, const double* y);

/// The λ ≥ 0 that (approximately) minimizes λ b_F + min(σ_box, k_b‖·‖)(a_c − λ a_F): candidates 0, the
/// breakpoints of σ_box, the bracket's end λ_max and the closed-form minimizer of the ball piece.
double dual_multiplier(const Vec2& a_c, const Vec2& a_f, double b_f, const VelocityBox& box, double kb);

}  // namespace relsafe::certify
