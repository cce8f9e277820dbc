#pragma once
// Internal: pieces of parameter-set loading shared with scenario loading.
#include <yaml-cpp/yaml.h>

#include "relsafe/sim/params.hpp"
#include "yaml_fields.hpp"

namespace relsafe::detail {

ParameterSet parse_parameter_set(const Field& root, const ParameterSetChecks& checks = {});
NoiseModel read_noise(const Field& f, const char* scale_key_uniform, const char* scale_key_gaussian);
YAML::Node load_yaml_file(const std::string& path);
YAML::Node parse_yaml_text(const std::string& text, const std::string& source);
/// Sets root[a][b]... = value for "a.b...=value" (value parsed as YAML). `what` names it in errors.
void apply_override(YAML::Node root, const std::string& assignment, const std::string& what);

}  // namespace relsafe::detail
