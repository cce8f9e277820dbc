#pragma once
// The bundled examples of the source tree, for tests: their paths, the parameter sets by name, and their text.
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <string_view>

#include "relsafe/sim/params.hpp"
#include "relsafe/testing/source_dir.hpp"

namespace relsafe::testing {

/// <source tree>/examples/<rel>, e.g. example_path("scenarios/s442_cor1_vs_prop2.yaml").
inline std::string example_path(std::string_view rel) {
  std::string path = source_dir();
  path.append("/examples/").append(rel);
  return path;
}

/// The bundled parameter set examples/params/<name>.yaml, e.g. bundled("thesis-4.4").
inline ParameterSet bundled(std::string_view name) {
  std::string rel("params/");
  rel.append(name).append(".yaml");
  return load_parameter_set(example_path(rel));
}

/// The whole content of the file at `path` (bytes as they are).
inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// `text` with its first `from` replaced by `to` (a test bug if `from` is absent).
inline std::string replace_first(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::logic_error("test bug: '" + from + "' not in the text");
  return text.replace(at, from.size(), to);
}

}  // namespace relsafe::testing
