#include "relsafe/sim/consistency.hpp"

namespace relsafe {

NeesConsistency nees_consistency(std::span<const double> anees, double mean, double median, int dof, int samples,
                                 double confidence) {
  NeesConsistency c;
  c.dof = dof;
  c.samples = samples;
  c.steps = static_cast<int>(anees.size());
  c.confidence = confidence;
  c.chi2_median = chi2_quantile(0.5, dof);
  if (samples <= 0 || anees.empty()) return c;
  const NeesBand band = anees_band(dof, samples, confidence);
  c.band_lo = band.lo;
  c.band_hi = band.hi;
  int in = 0, above = 0, below = 0;
  for (double a : anees) {
    if (a > band.hi) ++above;
    else if (a < band.lo) ++below;
    else ++in;
  }
  const double steps = static_cast<double>(anees.size());
  c.fraction_in_band = in / steps;
  c.fraction_above_band = above / steps;
  c.fraction_below_band = below / steps;
  c.mean = mean;
  c.median = median;
  return c;
}

}  // namespace relsafe
