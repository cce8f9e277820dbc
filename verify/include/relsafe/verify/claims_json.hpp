#pragma once
/// @file claims_json.hpp
/// The JSON documents of the claims' searches (schema in docs/claims.md): one claim's result, the whole
/// `relsafe falsify --json` document and a counterexample's `counterexample.json` (without its replay block).
/// The command line writes them; the Python module returns them as dicts.
#include <cstdint>
#include <span>
#include <string>

#include <nlohmann/json.hpp>

#include "relsafe/verify/counterexample.hpp"
#include "relsafe/verify/falsifier.hpp"

namespace relsafe::verify {

/// Both sides of one inequality at an exact witness.
nlohmann::json exact_sides_json(const ExactSides& s);
/// The Theorem 6 Markov report, with its exact two-point law when computed.
nlohmann::json markov_json(const MarkovReport& m, const std::optional<ExactTwoPointTail>& ex);
/// One entry of `claims`: verdict, witness (double and exact), sides, budgets, seed.
nlohmann::json claim_result_json(const Claim& claim, const ClaimResult& r);
/// The `relsafe falsify --json` document of `results` (falsify_claims with `fo`; `time_budget` in seconds).
nlohmann::json falsify_json(const ParameterSet& ps, const std::string& parameter_file, const FalsifierOptions& fo,
                            double time_budget, std::span<const ClaimResult> results);
/// counterexample.json without `replay`: the search, the simplified exact instance, its sides and violation.
nlohmann::json counterexample_json(const Counterexample& cx, const ParameterSet& ps, const std::string& parameter_file,
                                   std::uint64_t seed, long budget, double time_budget);

}  // namespace relsafe::verify
