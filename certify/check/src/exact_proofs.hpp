#pragma once
/// @file exact_proofs.hpp
/// Internal to the checker: the proofs that are not a branch and bound's boxes (docs/certify.md, "Proofs anyone
/// can check"), each re-validated in exact rationals (mpq) from the data its file records:
///   assumption         assumption.kb_ball: U_ad's four corners, each |v|² ≤ k_b²; assumption.weights: w1 + w2 = 1;
///   markov             thm6.markov: Markov's inequality at z* = (2/η) E Γ₁ (5.17), and the worst-case tail at a
///                      rational lower bound of the threshold r* for the margin;
///   exact-multipliers  the identity violation = Σ λ_i slack_i + A‖p̂‖² + B over polynomials, λ_i ≥ 0, and
///                      max(B, Aρ² + B) ≤ 0 (the `*.decrease` claims);
///   closed-form        activation.range: r_act ≥ 2R + ε + 2sT_s, ε and s re-derived from the tags, the noise and
///                      U_ad's corners;
///   share-lemmas       `<family>.sampled`: each robot's lemma, embedded or a sibling file (ProofDirectory), its
///                      w and γ the claim's robot's or the recorded other robot's (`other_robot`);
///   attained-margin    lipschitz.linear by the difference quotient, an everywhere claim by the shrunk norm: the
///                      identities over polynomials (√ a named symbol, max split into cases), multipliers ≥ 0,
///                      negative semidefinite remainders by Gershgorin (attained_margin.hpp's arguments).
/// A piece that is missing or does not hold is a rejection naming it (ProofCheck::reason).
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "relsafe/proofcheck/proof_check.hpp"

namespace relsafe::proofcheck {

/// The check of a file whose `method` is one of the exact methods; nothing when it is not one.
/// `out` carries the claim and the method already read.
/// `directory`: where a `.sampled` file's sibling lemmas are read from (none: such a file is rejected).
std::optional<ProofCheck> check_exact_proof(const nlohmann::json& proof, ProofCheck out, const std::string& source,
                                            ProofDirectory* directory);

}  // namespace relsafe::proofcheck
