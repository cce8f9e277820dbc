#pragma once
// Internal: typed, validated access to YAML fields with error messages that name the file and key.
#include <yaml-cpp/yaml.h>

#include <functional>
#include <initializer_list>
#include <string>
#include <vector>

#include "relsafe/sim/input_error.hpp"

namespace relsafe::detail {

/// A node and where it is: the file (or override) and the dotted key path.
struct Field {
  YAML::Node node;
  std::string source;
  std::string path;

  bool present() const { return node.IsDefined() && !node.IsNull(); }
  Field child(const std::string& key) const {
    YAML::Node c = present() && node.IsMap() ? node[key] : YAML::Node(YAML::NodeType::Undefined);
    return {c, source, path.empty() ? key : path + "." + key};
  }
  Field at(std::size_t i) const { return {node[i], source, path + "[" + std::to_string(i) + "]"}; }
  [[noreturn]] void fail(const std::string& expected) const;
  std::string shown() const;  ///< the value as written, for messages

  // Typed readers. `required` ones fail when absent; the others return the default.
  void require_map() const;
  /// Fails on keys outside `allowed` (typos are errors, not silently ignored).
  void allow_keys(std::initializer_list<const char*> allowed) const;
  void allow_keys(const std::vector<std::string>& allowed) const;
  double number() const;
  double number_or(double dflt) const { return present() ? number() : dflt; }
  long long integer() const;
  bool boolean() const;
  std::string string() const;
  std::vector<double> numbers(std::size_t expected_size) const;  ///< a sequence of numbers
};

// Range checks used across files.
double positive(const Field& f, double v);
double nonnegative(const Field& f, double v);
double in_open_unit(const Field& f, double v);

}  // namespace relsafe::detail
