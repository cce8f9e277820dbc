#pragma once
/// @file consistency.hpp
/// Is an estimator's covariance a statement about its error? NEES statistics over Monte Carlo runs and
/// their χ² band (Bar-Shalom, Li & Kirubarajan, "Estimation with Applications to Tracking and
/// Navigation", §5.4.2). See docs/trust.md ("Consistency").
///
/// For a consistent filter the NEES ε = eᵀP⁻¹e of an n-dimensional state is χ²(n). The average of M
/// independent ones at one time step (M = runs × robots), ε̄ = (1/M)Σε, has Mε̄ ~ χ²(nM), so with
/// confidence c it lies in the band anees_band(n, M, c) (statistics.hpp). A filter whose ε̄ sits above
/// the band believes its error is smaller than it is.
#include <span>

#include "relsafe/sim/statistics.hpp"

namespace relsafe {

/// NEES over a campaign.
struct NeesConsistency {
  int dof = 3;
  int samples = 0;  ///< NEES values averaged per step (runs × robots)
  int steps = 0;    ///< time steps
  double confidence = 0.95;
  double band_lo = 0.0, band_hi = 0.0;  ///< per-step band (anees_band)
  double mean = 0.0;                    ///< mean of all values (expected: dof)
  double median = 0.0;                  ///< median of all values (statistics.hpp; expected: chi2_median)
  double chi2_median = 0.0;             ///< median of χ²(dof)
  double fraction_in_band = 0.0;        ///< of the steps, ANEES inside the band
  double fraction_above_band = 0.0;     ///< ANEES above: over-confident
  double fraction_below_band = 0.0;     ///< ANEES below: under-confident
};

/// Statistics of `anees` (one average per step over `samples` values), with the `mean` and `median`
/// of all the values averaged.
NeesConsistency nees_consistency(std::span<const double> anees, double mean, double median, int dof, int samples,
                                 double confidence = 0.95);

}  // namespace relsafe
