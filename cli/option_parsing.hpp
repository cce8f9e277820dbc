#pragma once
// Strict parsing of command-line values, shared by every command: seeds are decimal integers from 0 to
// 2^64 - 1 (CLI11 alone would wrap "-1" and saturate "18446744073709551616"), thread counts 0 to
// kMaxThreads, comma lists are finite numbers with nothing after them. Refusals happen while the command
// line is parsed, before any work (docs/security.md, "Inputs and limits").
#include <CLI/CLI.hpp>

#include <cstddef>
#include <initializer_list>
#include <string>
#include <vector>

namespace relsafe::cli {

inline constexpr int kMaxThreads = 1024;

/// CLI11 check: a decimal integer from 0 to 2^64 - 1, digits only.
CLI::Validator seed_value();
/// CLI11 check: a decimal integer from `lo` to `hi`.
CLI::Validator integer_in(long long lo, long long hi);
/// CLI11 check: a thread count, 0 (all cores) to kMaxThreads.
CLI::Validator thread_count();
/// CLI11 check: a finite number from `lo` to `hi`.
CLI::Validator number_in(double lo, double hi);

/// "a,b,c": `counts` says how many numbers are allowed, each finite and in [lo, hi]; spaces around an
/// item are allowed, nothing else. Throws InputError(option, "", "expected <form>, got '<text>'").
std::vector<double> parse_number_list(const std::string& text, const std::string& option, const std::string& form,
                                      std::initializer_list<std::size_t> counts, double lo, double hi);

}  // namespace relsafe::cli
