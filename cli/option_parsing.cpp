#include "option_parsing.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "relsafe/sim/input_error.hpp"

namespace relsafe::cli {
namespace {

std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  const auto e = s.find_last_not_of(" \t");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

bool to_number(const std::string& item, double& out) {
  const std::string t = trimmed(item);
  if (t.empty()) return false;
  const char* first = t.data() + (t[0] == '+' ? 1 : 0);
  const auto [end, ec] = std::from_chars(first, t.data() + t.size(), out);
  return ec == std::errc() && end == t.data() + t.size() && std::isfinite(out);
}

}  // namespace

double parse_number(const std::string& option, const std::string& text) {
  double x = 0.0;
  if (!to_number(text, x)) throw InputError(option, "", "expected a finite number, got '" + text + "'");
  return x;
}

std::vector<double> parse_number_list(const std::string& option, const std::string& text, std::size_t count,
                                      char separator) {
  std::vector<double> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = text.find(separator, start);
    const std::string item = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
    double x = 0.0;
    if (out.size() == count || !to_number(item, x)) break;
    out.push_back(x);
    if (end == std::string::npos) {
      if (out.size() == count) return out;
      break;
    }
    start = end + 1;
  }
  throw InputError(option, "",
                   fmt::format("expected {} finite numbers separated by '{}', got '{}'", count, separator, text));
}

long long parse_count(const std::string& option, const std::string& text, long long lo, long long hi,
                      long long all_value) {
  const std::string t = trimmed(text);
  if (all_value >= 0 && t == "all") return all_value;
  long long n = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), n);
  if (t.empty() || ec != std::errc() || end != t.data() + t.size() || n < lo || n > hi)
    throw InputError(option, "",
                     fmt::format("expected an integer from {} to {}{}, got '{}'", lo, hi, all_value >= 0 ? " or 'all'" : "",
                                 text));
  return n;
}

void check_time_budget(const std::string& option, double seconds) {
  if (!(seconds > 0.0 && seconds <= kMaxTimeBudget))
    throw InputError(option, "", fmt::format("expected seconds in (0, {:g}], got {}", kMaxTimeBudget, seconds));
}

void require_finite(const std::string& option, double value, double lo, bool strict, const std::string& what) {
  if (std::isfinite(value) && (strict ? value > lo : value >= lo)) return;
  throw InputError(option, "", fmt::format("expected {} (a finite number {} {:g}), got {}", what, strict ? ">" : ">=", lo,
                                           value));
}

}  // namespace relsafe::cli
