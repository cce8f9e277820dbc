#include "option_parsing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>

#include "relsafe/sim/input_error.hpp"

namespace relsafe::cli {

namespace {

std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

/// The whole of `s` as a T by std::from_chars (no sign for unsigned T, no leading '+', no spaces).
template <class T>
bool parse_whole(const std::string& s, T& out) {
  if (s.empty()) return false;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), out);
  return res.ec == std::errc() && res.ptr == s.data() + s.size();
}

}  // namespace

CLI::Validator seed_value() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        std::uint64_t v = 0;
        if (!parse_whole(s, v)) return "expected a decimal integer from 0 to 18446744073709551615, got '" + s + "'";
        return {};
      },
      "SEED in 0..2^64-1", "seed");
}

CLI::Validator integer_in(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        long long v = 0;
        if (!parse_whole(s, v) || v < lo || v > hi)
          return fmt::format("expected a decimal integer from {} to {}, got '{}'", lo, hi, s);
        return {};
      },
      fmt::format("INT in {}..{}", lo, hi), "integer range");
}

CLI::Validator thread_count() { return integer_in(0, kMaxThreads); }

CLI::Validator number_in(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        double v = 0.0;
        if (!parse_whole(s.size() > 1 && s[0] == '+' ? s.substr(1) : s, v) || !std::isfinite(v) || v < lo || v > hi)
          return fmt::format("expected a finite number from {:g} to {:g}, got '{}'", lo, hi, s);
        return {};
      },
      fmt::format("NUMBER in [{:g}, {:g}]", lo, hi), "number range");
}

std::vector<double> parse_number_list(const std::string& text, const std::string& option, const std::string& form,
                                      std::initializer_list<std::size_t> counts, double lo, double hi, char separator) {
  auto refuse = [&](const std::string& why) {
    throw InputError(option, "", fmt::format("expected {}{}, got '{}'", form, why, text));
  };
  std::vector<double> out;
  for (std::size_t start = 0;;) {
    const std::size_t end = text.find(separator, start);
    const std::string item = trimmed(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    double v = 0.0;
    if (!parse_whole(item.size() > 1 && item[0] == '+' ? item.substr(1) : item, v) || !std::isfinite(v))
      refuse(fmt::format(" (finite numbers separated by '{}')", separator));
    if (v < lo || v > hi) refuse(fmt::format(" (each from {:g} to {:g})", lo, hi));
    out.push_back(v);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  if (std::find(counts.begin(), counts.end(), out.size()) == counts.end()) refuse("");
  return out;
}

long long parse_count(const std::string& option, const std::string& text, long long lo, long long hi,
                      long long all_value) {
  const std::string t = trimmed(text);
  if (all_value >= 0 && t == "all") return all_value;
  long long n = 0;
  if (!parse_whole(t, n) || n < lo || n > hi)
    throw InputError(
        option, "",
        fmt::format("expected an integer from {} to {}{}, got '{}'", lo, hi, all_value >= 0 ? " or 'all'" : "", text));
  return n;
}

void check_time_budget(const std::string& option, double seconds) {
  if (!(seconds > 0.0 && seconds <= kMaxTimeBudget))
    throw InputError(option, "", fmt::format("expected seconds in (0, {:g}], got {}", kMaxTimeBudget, seconds));
}

void require_finite(const std::string& option, double value, double lo, bool strict, const std::string& what) {
  if (std::isfinite(value) && (strict ? value > lo : value >= lo)) return;
  throw InputError(option, "",
                   fmt::format("expected {} (a finite number {} {:g}), got {}", what, strict ? ">" : ">=", lo, value));
}

}  // namespace relsafe::cli
