#pragma once
/// @file proof_parsing.hpp
/// Internal to the checker: reading a proof file's keys and exact numbers (proof_check.cpp), shared by the
/// branch-and-bound checks and the exact proofs' checks (exact_proofs.cpp). Every reader throws InputError
/// (file, key, expectation) for a key that is missing or of the wrong type.
#include <gmpxx.h>

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "relsafe/verify/claim_functions.hpp"

namespace relsafe::proofcheck {

const nlohmann::json& member(const nlohmann::json& j, const char* key, const std::string& source);
std::string text(const nlohmann::json& j, const char* key, const std::string& source);
/// "n", "-n" or "n/d" (d > 0), exactly.
mpq_class parse_rational(const std::string& s, const std::string& source, const char* key);
/// j[key], a string holding an exact rational.
mpq_class rational_member(const nlohmann::json& j, const char* key, const std::string& source);
/// A C99 hexadecimal floating-point literal, exactly.
mpq_class hex_value(const nlohmann::json& j, const std::string& source, const char* key);
/// The double equal to q, when q is one.
std::optional<double> exact_double(const mpq_class& q);
std::string text_of(const mpq_class& q);

/// The file's `constants`, exactly as written.
struct FileConstants {
  verify::ClaimConstants<mpq_class> k{};
  verify::ClaimOptions options;
  mpq_class v_box[2][2];  ///< [[lo_x, hi_x], [lo_y, hi_y]], each a double's exact value
  mpq_class Ts;
};
FileConstants read_constants(const nlohmann::json& proof, const std::string& source);

}  // namespace relsafe::proofcheck
