#pragma once
/// @file feasibility.hpp
/// QP feasibility of a family's safety filter (`qp.feasible.<family>`): where does no admissible
/// velocity satisfy the family's half-plane? The filter's QP min ‖v − v_ref‖² s.t. a(p̂)ᵀv ≤ b(p̂),
/// v ∈ U_ad is infeasible exactly where the feasibility margin
///     φ(p̂) = b(p̂) − min_{v ∈ U_ad} a(p̂)ᵀv        (the box's support in the direction −a)
/// is negative. The half-plane is the core's family_halfplane, so φ is one templated formula,
/// evaluated in double for the radius profile and in intervals for the proof.
///
/// The claim: every estimate outside the collision disc and in the domain, 2R ≤ ‖p̂‖ ≤ ρ_max, has a
/// feasible QP (φ ≥ 0). The families depend on p̂ through p̂ itself and ‖p̂‖, so up to the box they are
/// rotation invariant: the region is reported by radius, in the worst and the best direction.
#include <optional>
#include <vector>

#include "relsafe/certify/prover.hpp"
#include "relsafe/certify/reduced_claims.hpp"
#include "relsafe/core/conditions.hpp"
#include "relsafe/core/safety_filter.hpp"
#include "relsafe/sim/params.hpp"
#include "relsafe/verify/exact.hpp"

namespace relsafe::certify {

/// The decentralized families checked for feasibility (cor1, prop1, prop2, thm5, thm6).
std::vector<Family> feasibility_families();

struct RadialProfileRow {
  double radius = 0.0;
  double margin_min = 0.0;  ///< min over sampled directions of φ(r u): < 0 ⇒ some direction infeasible
  double margin_max = 0.0;  ///< max over directions: < 0 ⇒ every direction infeasible
};

struct FeasibilityRegion {
  Family family = Family::cor1;
  int robot = 1;
  std::optional<double> share;  ///< the robot's share w when the certificate's --shares set it
  /// Largest ‖p̂‖ at which some direction is infeasible (0 if none), and that direction [deg].
  double infeasible_radius_worst = 0.0;
  double worst_direction_deg = 0.0;
  /// Largest ‖p̂‖ up to which every direction is infeasible (0 if none), and the direction that
  /// becomes feasible first beyond it [deg].
  double infeasible_radius_best = 0.0;
  double best_direction_deg = 0.0;
  double two_R = 0.0, two_R_minus_gamma = 0.0;
  int directions = 0;  ///< sampled directions (the radii are refined by bisection along them)
  std::vector<RadialProfileRow> profile;
};

/// What analyze_qp_feasibility computes. Both give the same radii and directions, bit for bit; `radii` skips
/// the runs of samples along a direction whose signs one interval evaluation over the run decides (a sweep).
enum class FeasibilityOutput { profile_and_radii, radii };

/// Radius profile and infeasible radii of one family for robot `robot` (sampled: numbers, not a proof):
/// φ at radii ρ_max·i/radii (i = 0..radii) in `directions` directions, the radii refined by bisection.
FeasibilityRegion analyze_qp_feasibility(Family family, const ParameterSet& ps, int robot, int directions = 720,
                                         int radii = 400,
                                         FeasibilityOutput output = FeasibilityOutput::profile_and_radii);

/// The claim ∀ p̂ with 2R ≤ ‖p̂‖ ≤ ρ_max: φ(p̂) ≥ 0, by interval branch and bound over [−ρ_max, ρ_max]².
/// A counterexample is confirmed by evaluating φ in interval arithmetic at the point (a rigorous sign).
/// With `r_min`, the claim over r_min ≤ ‖p̂‖ ≤ ρ_max instead (one neighbour at distance ≥ d: joint_feasibility.hpp).
ProverResult prove_qp_feasible(Family family, const ParameterSet& ps, int robot, const ProverOptions& opt = {},
                               std::optional<double> r_min = {});

/// The feasibility claim at one estimate, in interval arithmetic at the point (rigorous signs):
/// `counterexample()` when 2R <= ‖p̂‖ <= ρ_max certainly holds and φ(p̂) < 0 certainly.
verify::ExactEvaluation check_qp_feasibility_at(Family family, const ParameterSet& ps, int robot, const Vec2& p_hat,
                                                std::optional<double> r_min = {});

/// A point interval as its double, else "[lo, hi]": how a sign checked at a point is printed.
std::string interval_text(const Interval& x);

/// The robot's condition constants as the claims use them.
ConditionParams<double> family_constants(Family family, const ParameterSet& ps, int robot);

}  // namespace relsafe::certify
