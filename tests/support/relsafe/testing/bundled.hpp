#pragma once
// The bundled examples of the source tree, for tests: their paths and the parameter sets by name.
#include <string>
#include <string_view>

#include "relsafe/sim/params.hpp"

namespace relsafe::testing {

/// RELSAFE_SOURCE_DIR/examples/<rel>, e.g. example_path("scenarios/s442_cor1_vs_prop2.yaml").
inline std::string example_path(std::string_view rel) {
  std::string path(RELSAFE_SOURCE_DIR);
  path.append("/examples/").append(rel);
  return path;
}

/// The bundled parameter set examples/params/<name>.yaml, e.g. bundled("thesis-4.4").
inline ParameterSet bundled(std::string_view name) {
  std::string rel("params/");
  rel.append(name).append(".yaml");
  return load_parameter_set(example_path(rel));
}

}  // namespace relsafe::testing
