#pragma once
// Strict parsing of command-line values, shared by every command: seeds are decimal integers from 0 to
// 2^64 - 1 (CLI11 alone would wrap "-1" and saturate "18446744073709551616"), thread counts 0 to
// kMaxThreads, lists are finite numbers with nothing after them, counts are whole integers. Refusals are
// InputErrors naming the option (exit 2) and happen before any work (docs/security.md, "Inputs and limits").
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

/// "a,b,c" (or with another `separator`, e.g. "t0:t1"): `counts` says how many numbers are allowed, each
/// finite and in [lo, hi]; blanks around an item are allowed, nothing else. `form` describes the value for the
/// message: InputError(option, "", "expected <form>, got '<text>'").
std::vector<double> parse_number_list(const std::string& text, const std::string& option, const std::string& form,
                                      std::initializer_list<std::size_t> counts, double lo, double hi,
                                      char separator = ',');

/// An integer count in [lo, hi], or the word `all` when all_value >= 0 (which it then returns).
long long parse_count(const std::string& option, const std::string& text, long long lo, long long hi,
                      long long all_value = -1);

/// --time-budget: the wall-clock safety net of the searches (relsafe/verify/deadline.hpp), in seconds.
inline constexpr double kDefaultTimeBudget = 300.0;
inline constexpr double kMaxTimeBudget = 86400.0;
/// Checks a --time-budget value: seconds in (0, kMaxTimeBudget].
void check_time_budget(const std::string& option, double seconds);

/// Checks of numbers CLI11 already parsed: finite, and >= lo (or > lo when `strict`). Throws InputError.
void require_finite(const std::string& option, double value, double lo, bool strict, const std::string& what);

}  // namespace relsafe::cli
