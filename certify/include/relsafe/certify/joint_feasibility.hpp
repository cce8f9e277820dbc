#pragma once
/// @file joint_feasibility.hpp
/// Joint feasibility of a family's multi-neighbour QP (`qp.joint.<family>`): with k neighbours whose
/// estimates all lie at distance ≥ d (d ≤ ‖p̂_j‖ ≤ ρ_max, in any directions), does
///     { v ∈ U_ad : a(p̂_j)ᵀv ≤ b(p̂_j), j = 1..k }
/// — the polygon of core's filter_velocity_neighbours / solve_box_halfplanes_qp — stay non-empty?
///
/// The argument (docs/certify.md, "Joint feasibility"), for a robot's half-planes as in
/// conditions.hpp, a(p̂) = p̂:
///  1. b(p̂) ≥ 0 for every d ≤ ‖p̂‖ ≤ ρ_max and 0 ∈ U_ad ⇒ v = 0 satisfies every half-plane: feasible
///     for every k. Proved by interval branch and bound over p̂ (the two-robot claim "v = 0 admissible").
///  2. b(p̂₀) < 0 at some p̂₀ of the annulus ⇒ two neighbours at p̂₀ and −p̂₀ (a₂ = −a₁) leave no v at
///     all: adding a₁ᵀv ≤ b₁ and −a₁ᵀv ≤ b₂ gives 0 ≤ b₁ + b₂ < 0. Infeasible for every k ≥ 2 (more
///     neighbours only add constraints). The witness's sign is checked in interval arithmetic at the point.
///  3. k = 1 is `qp.feasible.<family>` over d ≤ ‖p̂‖ ≤ ρ_max (the box's support function φ).
/// So the largest proved k is k_max (case 1), 1 (case 2 with case 3 proved) or 0; the geometry of the
/// box never makes it 2 or more below k_max.
#include <optional>
#include <string>
#include <vector>

#include "relsafe/certify/feasibility.hpp"
#include "relsafe/certify/prover.hpp"

namespace relsafe::certify {

struct JointFeasibilityOptions {
  int k_max = 8;                   ///< largest number of neighbours asked about (1 … kMaxQpHalfPlanes)
  std::optional<double> distance;  ///< d; default: 2R of the robot (default_joint_distance)
};

struct JointFeasibility {
  Family family = Family::cor1;
  int robot = 1;
  std::optional<double> share;  ///< the robot's share w when the certificate's --shares set it
  double distance = 0.0;        ///< d used
  int k_max = 8;
  /// Verdict of "k_max neighbours at distance ≥ d always leave an admissible input".
  ProofStatus status = ProofStatus::unknown;
  int largest_proved_k = 0;                      ///< k_max, 1 or 0 (see the file comment)
  std::optional<int> failing_k;                  ///< smallest k with a checked witness (1 or 2)
  std::vector<Vec2> witness;                     ///< the failing_k neighbours' estimates p̂_j in the robot's frame
  std::optional<verify::ExactEvaluation> exact;  ///< the witness, checked in interval arithmetic at the point
  std::optional<double> margin;  ///< proved: certified min of b over the annulus; falsified: −violation
  /// Crowding limit d*: b(d*) = 0 (below it, two opposite neighbours leave no input). Unset when b < 0 up to ρ_max.
  std::optional<double> crowding_limit;
  long boxes = 0;
  double coverage = 0.0;
  std::string stopped_by;
  std::string method;
};

/// 2R of the robot: the smallest distance of a neighbour outside the collision disc.
double default_joint_distance(const ParameterSet& ps, int robot);

/// d* with b(d*) = 0 for the family's right-hand side along a ray (b depends on ‖p̂‖ only and does not
/// decrease with it for every family of conditions.hpp), by bisection on [0, ρ_max]: 0 when b(0) ≥ 0,
/// unset when b(ρ_max) < 0.
std::optional<double> crowding_limit(Family family, const ParameterSet& ps, int robot);

/// Two neighbours at p̂ and −p̂, both at distance ≥ d, in interval arithmetic at the point:
/// `counterexample()` when the hypotheses certainly hold and b(p̂) + b(−p̂) < 0 certainly (no v at all).
verify::ExactEvaluation check_opposite_neighbours(Family family, const ParameterSet& ps, int robot, double d,
                                                  const Vec2& p_hat);

/// Decides the joint claim (cases 1–3 above); each prover pass gets `opt`.
JointFeasibility decide_joint_feasibility(Family family, const ParameterSet& ps, int robot,
                                          const JointFeasibilityOptions& jo, const ProverOptions& opt = {});

}  // namespace relsafe::certify
