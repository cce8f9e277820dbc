#pragma once
/// @file proof_check.hpp
/// The independent checker of proof files (certify/proof_export.hpp, docs/certify.md "Proofs anyone can
/// check"). It rebuilds the claim's domain from the file's constants (verify::claim_domain), walks the split
/// tree (each split point strictly inside its box, so the leaves partition the domain exactly), checks that
/// every leaf box is the one the tree gives, and re-evaluates the claim's templated function on every leaf in
/// RationalInterval: the recorded hypothesis must certainly fail on the box, or the conclusion certainly hold
/// with the recorded bound, in the recorded enclosure form (natural, or natural ∩ mean-value) and with the
/// recorded λ for the duality step. GMP rationals only: no optimizer, no interval library, no floating point.
#include <cstddef>
#include <functional>
#include <map>
#include <optional>
#include <set>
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

class ProofDirectory;

/// Checks one proof file's JSON. `source` names it in messages. Throws relsafe::InputError when the JSON
/// is not a proof file (no schema, wrong schema, missing keys of the wrong type); a well-formed proof that
/// does not hold is `rejected`, never an exception. A file whose lemmas are sibling files (a `.sampled` entry
/// closed by another entry's proof) reads them from `directory`; without one it is rejected.
ProofCheck check_proof(const nlohmann::json& proof, const std::string& source, ProofDirectory* directory = nullptr);

/// A directory of proof files, each checked once: a file named as a sibling lemma by several entries (or checked on
/// its own too) is read, digested and checked the first time, and its verdict reused.
class ProofDirectory {
 public:
  /// The bytes of the file `name` of the directory, nothing when there is none (the caller's reader: its limits
  /// and its errors). `source_prefix` + name names a file in messages.
  using Reader = std::function<std::optional<std::string>(const std::string& name)>;
  ProofDirectory(Reader read, std::string source_prefix);

  struct File {
    bool found = false;
    std::size_t bytes = 0;
    std::string fnv1a64;  ///< FNV-1a 64 of the bytes, 16 hex digits (how a sibling is named with its size)
    nlohmann::json head;  ///< the file's `claim` and `constants` (what a lemma's conditions read)
    ProofCheck check;     ///< its verdict
  };
  /// The file `name`, checked (once). Throws InputError for a file that is not a proof file.
  File file(const std::string& name);

 private:
  Reader read_;
  std::string prefix_;
  std::map<std::string, File> files_;
  std::set<std::string> in_progress_;  ///< a file naming itself through its siblings is rejected, not recursed into
};

}  // namespace relsafe::proofcheck
