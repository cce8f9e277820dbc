#include "relsafe/core/random.hpp"

#include <fmt/format.h>

namespace relsafe {

std::string NoiseModel::describe() const {
  switch (kind) {
    case Kind::uniform: return fmt::format("uniform(±{:g})", scale);
    case Kind::gaussian: return fmt::format("gaussian(σ={:g})", scale);
    case Kind::none: break;
  }
  return "none";
}

}  // namespace relsafe
