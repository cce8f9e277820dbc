// Fuzz targets of relsafe::sim: the parameter-set parser and the scenario loader (fuzz_targets.hpp).
#include <string>
#include <vector>

#include "fuzz_targets.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/params.hpp"
#include "relsafe/sim/scenario.hpp"

namespace relsafe::fuzz {

int parameter_set(const std::uint8_t* data, std::size_t size) {
  try {
    parse_parameter_set(std::string(reinterpret_cast<const char*>(data), size), "fuzz/params.yaml");
  } catch (const InputError&) {
  }
  return 0;
}

int scenario(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ScenarioLoadOptions opt;
  for (std::size_t start = 0; start < text.size();) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    if (text.compare(start, 3, "#! ") == 0) opt.overrides.push_back(text.substr(start + 3, end - start - 3));
    start = end + 1;
  }
  try {
    // `params: FILE` resolves below fuzz/, which does not exist: only inline parameter sets load.
    parse_scenario(text, "fuzz/scenario.yaml", opt);
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace relsafe::fuzz
