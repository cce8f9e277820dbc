#pragma once
/// @file proof_export.hpp
/// Proof files (`relsafe certify --proof DIR`, schema kProofSchema, docs/certify.md "Proofs anyone can
/// check"): for a claim the branch and bound proved, the claim as it was decided (id, constants, domain,
/// method) and the proof the pass found — its tree of splits and, per leaf box, how it was discharged
/// (the hypothesis certainly violated or the conclusion certainly holding), the enclosure form, the
/// duality step's λ and the bound obtained. Every number is exact: rationals ("n/d") for the claim's
/// data, hexadecimal floating-point literals for the boxes, λ and bounds (doubles, converted exactly).
/// relsafe::proofcheck re-validates the file in exact rational arithmetic.
#include <cstddef>
#include <functional>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "relsafe/certify/certificate.hpp"

namespace relsafe::certify {

inline constexpr const char* kProofSchema = "relsafe.proof/1";

/// "<claim>.json", with ".r2" for robot 2 and ".w<share>" for a --shares entry before the extension.
std::string proof_file_name(const CertificateEntry& e);

/// How a proof file names a sibling file of the same directory (a `.sampled` entry's share lemma that is another
/// entry's proof): its size and FNV-1a 64 of its bytes, as 16 hex digits (not a cryptographic digest: it
/// catches a changed or replaced file, not a forged one).
struct FileDigest {
  std::size_t bytes = 0;
  std::string fnv1a64;
};
FileDigest file_digest(const std::string& bytes);

/// The proof file of a proved entry: checkable when the entry carries its proof (CertificateEntry::proof),
/// else a file that names the method and says it is not exportable yet. A file naming siblings takes their
/// digests from `siblings` (by file name) when given, else serializes them to compute it.
nlohmann::json proof_json(const Certificate& cert, const CertificateEntry& e,
                          const std::map<std::string, FileDigest>* siblings = nullptr);
/// The bytes of the entry's proof file (its JSON, one space indented, and a newline).
std::string proof_file_text(const Certificate& cert, const CertificateEntry& e,
                            const std::map<std::string, FileDigest>* siblings = nullptr);
/// Every proved entry's proof file, `write(name, bytes)` once each, each file serialized once: the files that
/// name siblings come last, with the digests of the bytes written.
void write_proof_files(const Certificate& cert,
                       const std::function<void(const std::string& name, const std::string& bytes)>& write);

}  // namespace relsafe::certify
