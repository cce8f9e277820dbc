#include "relsafe/verify/deadline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace relsafe::verify {

Deadline Deadline::after(double seconds) {
  Deadline d;
  if (std::isfinite(seconds) && seconds > 0.0)
    d.at_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  return d;
}

double Deadline::remaining() const {
  if (!at_) return std::numeric_limits<double>::infinity();
  return std::max(0.0, std::chrono::duration<double>(*at_ - Clock::now()).count());
}

}  // namespace relsafe::verify
