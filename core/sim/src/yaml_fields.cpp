#include "yaml_fields.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace relsafe::detail {

std::string Field::shown() const {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return fmt::format("a list of {}", node.size());
  return "a mapping";
}

void Field::fail(const std::string& expected) const {
  throw InputError(source, path, "expected " + expected + ", got " + shown());
}

void Field::require_map() const {
  if (!present() || !node.IsMap()) fail("a mapping");  // a missing key's node throws on IsMap()
}

void Field::allow_keys(std::initializer_list<const char*> allowed) const {
  allow_keys(std::vector<std::string>(allowed.begin(), allowed.end()));
}

void Field::allow_keys(const std::vector<std::string>& allowed) const {
  if (!present()) return;
  require_map();
  for (const auto& kv : node) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string("(not a scalar)");
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InputError(source, path.empty() ? key : path + "." + key, "unknown key; expected one of: " + list);
    }
  }
}

double Field::number() const {
  if (!present() || !node.IsScalar()) fail("a number");
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    fail("a number");
  }
  if (!std::isfinite(v)) fail("a finite number");
  return v;
}

long long Field::integer() const {
  const double v = number();
  if (v != std::floor(v) || std::abs(v) > 9.0e15) fail("an integer");
  return static_cast<long long>(v);
}

bool Field::boolean() const {
  if (!present() || !node.IsScalar()) fail("true or false");
  try {
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    fail("true or false");
  }
}

std::string Field::string() const {
  if (!present() || !node.IsScalar()) fail("a string");
  return node.Scalar();
}

std::vector<double> Field::numbers(std::size_t expected_size) const {
  if (!present() || !node.IsSequence() || node.size() != expected_size)
    fail(fmt::format("a list of {} numbers", expected_size));
  std::vector<double> out;
  for (std::size_t i = 0; i < expected_size; ++i) out.push_back(at(i).number());
  return out;
}

double positive(const Field& f, double v) {
  if (!(v > 0.0)) f.fail("a number > 0");
  return v;
}
double nonnegative(const Field& f, double v) {
  if (!(v >= 0.0)) f.fail("a number >= 0");
  return v;
}
double in_open_unit(const Field& f, double v) {
  if (!(v > 0.0 && v < 1.0)) f.fail("a number strictly between 0 and 1");
  return v;
}

}  // namespace relsafe::detail
