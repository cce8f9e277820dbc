#pragma once
/// @file proof_check.hpp
/// The independent checker of proof files (certify/proof_export.hpp, docs/certify.md "Proofs anyone can
/// check"). It rebuilds the claim's domain from the file's constants (verify::claim_domain), walks the split
/// tree (each split point strictly inside its box, so the leaves partition the domain exactly), checks that
/// every leaf box is the one the tree gives, and re-evaluates the claim's templated function on every leaf in
/// RationalInterval: the recorded hypothesis must certainly fail on the box, or the conclusion certainly hold
/// with the recorded bound, in the recorded enclosure form (natural, or natural ∩ mean-value) and with the
/// recorded λ for the duality step. GMP rationals only: no optimizer, no interval library, no floating point.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace relsafe::proofcheck {

enum class ProofVerdict { valid, rejected, not_checkable };

struct ProofCheck {
  std::string claim;
  ProofVerdict verdict = ProofVerdict::rejected;
  std::string method;
  std::string symmetry_group = "none";  ///< valid: the symmetry the domain was reduced by (the file's `symmetry`)
  std::string symmetry;                 ///< valid: the reduced region in words ("over the quadrant, ..."; "" for none)
  std::optional<long> box;              ///< rejected: the box (leaf index) at fault, when one is
  std::string reason;                   ///< rejected: why; not_checkable: the file's reason
  long boxes = 0;                       ///< leaf boxes checked
  std::optional<std::string>
      margin;  ///< valid: the margin the boxes establish (exact), when some box used the conclusion
};

/// Checks one proof file's JSON. `source` names it in messages. Throws relsafe::InputError when the JSON
/// is not a proof file (no schema, wrong schema, missing keys of the wrong type); a well-formed proof that
/// does not hold is `rejected`, never an exception.
ProofCheck check_proof(const nlohmann::json& proof, const std::string& source);

}  // namespace relsafe::proofcheck
