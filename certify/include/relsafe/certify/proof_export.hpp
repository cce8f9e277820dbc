#pragma once
/// @file proof_export.hpp
/// Proof files (`relsafe certify --proof DIR`, schema kProofSchema, docs/certify.md "Proofs anyone can
/// check"): for a claim the branch and bound proved, the claim as it was decided (id, constants, domain,
/// method) and the proof the pass found — its tree of splits and, per leaf box, how it was discharged
/// (the hypothesis certainly violated or the conclusion certainly holding), the enclosure form, the
/// duality step's λ and the bound obtained. Every number is exact: rationals ("n/d") for the claim's
/// data, hexadecimal floating-point literals for the boxes, λ and bounds (doubles, converted exactly).
/// relsafe::proofcheck re-validates the file in exact rational arithmetic.
#include <string>

#include <nlohmann/json.hpp>

#include "relsafe/certify/certificate.hpp"

namespace relsafe::certify {

inline constexpr const char* kProofSchema = "relsafe.proof/1";

/// "<claim>.json", with ".r2" for robot 2 and ".w<share>" for a --shares entry before the extension.
std::string proof_file_name(const CertificateEntry& e);

/// The proof file of a proved entry: checkable when the entry carries its proof (CertificateEntry::proof),
/// else a file that names the method and says it is not exportable yet.
nlohmann::json proof_json(const Certificate& cert, const CertificateEntry& e);

}  // namespace relsafe::certify
