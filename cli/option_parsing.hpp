#pragma once
// Strict parsing of option values that CLI11 takes as text (lists, ranges, counts): the whole text must
// parse, every number must be finite, and a bad value is an InputError naming the option (exit 2).
#include <cstddef>
#include <string>
#include <vector>

namespace relsafe::cli {

/// A finite number written in full (surrounding blanks allowed), e.g. "0.25", "-3e-2".
double parse_number(const std::string& option, const std::string& text);

/// Exactly `count` finite numbers separated by `separator`, e.g. parse_number_list("--init", "1,2,0.5", 3).
std::vector<double> parse_number_list(const std::string& option, const std::string& text, std::size_t count,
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
