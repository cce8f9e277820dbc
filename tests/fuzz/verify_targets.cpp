// Fuzz target of relsafe::verify: the layout-file parser (fuzz_targets.hpp).
#include <string>

#include "fuzz_targets.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/verify/sensor_geometry.hpp"

namespace relsafe::fuzz {

int layout(const std::uint8_t* data, std::size_t size) {
  try {
    verify::parse_layout_set(std::string(reinterpret_cast<const char*>(data), size), "fuzz/layouts.yaml");
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace relsafe::fuzz
