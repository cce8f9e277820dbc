#pragma once
/// @file parameter_schema.hpp
/// The keys of a parameter set, written once: dotted key, shape, unit, allowed range, default, meaning
/// and the accessor into ParameterSet. Loading validates against this table (params.cpp); the
/// counterexample's scenario writer and the certificate's parameter listing iterate over it; the table
/// in docs/parameters.md is its rendering (parameter_schema_test.cpp checks every row).
///
/// The ranges are physical (lengths within 10 km, speeds within 1 km/s, gains within 10^4, ...), so
/// that the quantities the prover, the falsifier and the exact re-check derive from them stay finite;
/// check_derived_magnitudes() then bounds those derived quantities themselves.
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "relsafe/sim/params.hpp"

namespace relsafe {

/// How a key's value is written.
enum class ParameterShape {
  text,      ///< a string
  number,    ///< one number
  pair,      ///< [robot 1, robot 2]: one number per robot
  interval,  ///< [lo, hi] with lo < hi
  box,       ///< [[x_lo, x_hi], [y_lo, y_hi]]: two intervals
  tags,      ///< [[x, y], ...]: 1 to kMaxTags distinct points
  noise,     ///< {kind: none} | {kind: uniform, half_width: s} | {kind: gaussian, sigma: s}
};
/// "text", "number", "pair", "interval", "box", "tags", "noise" (docs/parameters.md's shape column).
std::string_view parameter_shape_name(ParameterShape s);

/// A key's value in a shape-independent form: `numbers` in the order written (a box's bounds row by row,
/// the tags' x, y pairs, a noise model's scale unless it is `none`), `text` for a text key or a noise kind.
struct ParameterValue {
  std::string text;
  std::vector<double> numbers;
};

/// Every number of a value lies in [lo, hi] (an end is excluded when its `_open` flag is set).
struct ParameterRange {
  double lo = 0.0, hi = 0.0;
  bool lo_open = false, hi_open = false;
  bool contains(double x) const { return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi); }
};

enum class ParameterPresence {
  required,    ///< the key must be present
  optional,    ///< the default applies when it is absent
  with_group,  ///< required when its enclosing mapping (e.g. safety.iss) is present, else the default applies
};

struct ParameterKey {
  std::string_view key;  ///< dotted: "safety.R", "safety.iss.M"
  ParameterShape shape;
  std::string_view unit;  ///< "m", "m/s", "1/s", "rad/s", "m^2", "" (a share, a probability, free text)
  ParameterRange range;   ///< unused for text; for noise, the range of its scale
  ParameterPresence presence;
  std::string_view default_text;  ///< what an absent optional key means ("" for required keys)
  std::string_view meaning;       ///< one line
  std::string_view constraint;    ///< a condition across keys checked after loading ("" if none)
  ParameterValue (*get)(const ParameterSet&);
  void (*set)(ParameterSet&, const ParameterValue&);
};

/// The table, in file order: name, description, safety.*, inputs.*, domain.*, sensors.*.
std::span<const ParameterKey> parameter_schema();
/// The entry of a dotted key, or nullptr.
const ParameterKey* find_parameter_key(std::string_view dotted_key);

/// "a number > 0 and <= 1000" (the words of the messages and of docs/parameters.md).
std::string describe_range(const ParameterRange& r);

/// A value as YAML flow text: 0.5, [0.5, 0.5], [[-0.5, 0.5], [-0.5, 0.5]], {kind: uniform, half_width: 0.5},
/// or a double-quoted string. Numbers print in their shortest round-trip form.
std::string yaml_flow_value(const ParameterKey& key, const ParameterValue& value);

/// The parameter set as a YAML document of every key of the schema (block mappings, flow values): loading
/// it gives back the same values.
std::string parameter_set_yaml_text(const ParameterSet& ps);

/// Bound on the quantities derived from a parameter set (e.g. alpha * rho_max^2): products of two of them,
/// as the prover's interval arithmetic and the exact re-check form, stay far inside double range.
inline constexpr double kMaxDerivedMagnitude = 1e15;

/// A quantity the analysis derives from several keys, with its worst value over the domain.
struct DerivedMagnitude {
  std::string formula;  ///< e.g. "alpha * rho_max^2"
  std::string keys;     ///< the keys it is made of, e.g. "safety.alpha, domain.rho_max"
  double value;
};
/// The derived quantities of `ps` the analysis layers form, at their worst over the domain.
std::vector<DerivedMagnitude> derived_magnitudes(const ParameterSet& ps);
/// Throws InputError(ps.source, keys, ...) for the first derived magnitude that is not finite or exceeds
/// kMaxDerivedMagnitude.
void check_derived_magnitudes(const ParameterSet& ps);

}  // namespace relsafe
