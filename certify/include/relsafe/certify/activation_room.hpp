#pragma once
/// @file activation_room.hpp
/// The activation-range claim `activation.range` (verify's evaluate_activation_claim) in closed form: with the
/// filters inactive over one T_s, the worst admissible inputs and the worst range error ε, the closest the robots
/// can come is r_act − ε − 2sT_s, so the smallest safe activation range is r* = 2R + ε + 2sT_s (docs/theory.md,
/// "Activation range"). The closed form is decided in exact rational arithmetic; the interval prover confirms it
/// on the claim itself, proving it at r* + resolution, and the witness search breaks it at r* − resolution.
#include <cstdint>
#include <string>

#include "relsafe/certify/prover.hpp"
#include "relsafe/sim/params.hpp"

namespace relsafe::certify {

struct ActivationRoom {
  double activation_range = 0.0;  ///< the set's r_act (safety.activation_range, or the scenario's filter's)
  double smallest_safe = 0.0;     ///< r* = 2R + ε + 2sT_s
  double range_error = 0.0;       ///< ε = noise + lever
  double noise = 0.0, lever = 0.0;
  bool noise_bounded = true;  ///< false for Gaussian range noise (3σ stands in for a bound)
  double speed = 0.0;         ///< s: the largest speed in U_ad ∩ {‖v‖ ≤ k_b}
  double Ts = 0.0;
  bool holds = false;  ///< r_act ≥ r*, decided exactly
  double margin =
      0.0;  ///< (r_act − ε − 2sT_s)² − 4R² computed exactly, rounded down (the entry's margin when it holds)
  double resolution = 0.0;                   ///< of the confirmation, m
  ProofStatus above = ProofStatus::unknown;  ///< the prover at r* + resolution (expected: proved)
  ProofStatus below = ProofStatus::unknown;  ///< the witness search at r* − resolution (expected: falsified)
  long boxes = 0;
  std::string noise_text, lever_text;
};

/// The closed form for robot `robot`'s claim of the set and its confirmation at r* ± `resolution`.
ActivationRoom analyze_activation_room(const ParameterSet& ps, int robot, double resolution, const ProverOptions& po,
                                       long falsifier_budget, std::uint64_t seed);

}  // namespace relsafe::certify
