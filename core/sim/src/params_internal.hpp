#pragma once
// Internal: pieces of parameter-set loading shared with scenario loading.
#include <yaml-cpp/yaml.h>

#include "relsafe/sim/params.hpp"
#include "yaml_fields.hpp"

namespace relsafe::detail {

ParameterSet parse_parameter_set(const Field& root, const ParameterSetChecks& checks = {});
/// {kind: none | uniform | gaussian, <scale key>: s} with 0 <= s <= max_scale.
NoiseModel read_noise(const Field& f, const char* scale_key_uniform, const char* scale_key_gaussian, double max_scale);
/// A tag list as sensors.tags1 takes it (1 to kMaxTags distinct points, each coordinate in its range).
TagMatrix read_tag_matrix(const Field& f);
/// Reads a YAML file through read_input_file (`what` names it in messages) and parse_yaml_text.
YAML::Node load_yaml_file(const std::string& path, std::string_view what);
/// Parses one strict YAML document (require_strict_yaml) whose top level is a mapping.
YAML::Node parse_yaml_text(const std::string& text, const std::string& source);
/// Sets root[a][b]... = value for "a.b...=value" (value parsed as YAML). `what` names it in errors.
void apply_override(YAML::Node root, const std::string& assignment, const std::string& what);

}  // namespace relsafe::detail
