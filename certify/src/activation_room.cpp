#include "relsafe/certify/activation_room.hpp"

#include "relsafe/verify/claims.hpp"
#include "relsafe/verify/exact_rational.hpp"
#include "relsafe/verify/falsifier.hpp"

namespace relsafe::certify {

ActivationRoom analyze_activation_room(const ParameterSet& ps, int robot, double resolution, const ProverOptions& po,
                                       long falsifier_budget, std::uint64_t seed) {
  ActivationRoom out;
  const verify::ActivationRangeError eps = verify::activation_range_error(ps);
  verify::Claim claim = verify::make_claim(verify::ClaimId::activation_range, ps, robot);
  const verify::ClaimConstants<double>& k = claim.constants;
  out.activation_range = k.activation_range;
  out.range_error = k.error_radius;
  out.noise = eps.noise;
  out.lever = eps.lever;
  out.noise_bounded = eps.bounded;
  out.noise_text = eps.noise_text;
  out.lever_text = eps.lever_text;
  out.speed = k.speed_bound;
  out.Ts = ps.Ts;
  out.resolution = resolution;
  out.smallest_safe = verify::smallest_safe_activation_range(k, ps.Ts);
  // Exactly: r_act − ε − 2sT_s ≥ 2R, with the constants' binary values.
  const verify::ClaimConstants<CGAL::Gmpq> kq{
      k.condition.cast<CGAL::Gmpq>([](double v) { return verify::exact_rational(v); }),
      verify::exact_rational(k.error_radius),
      verify::exact_rational(k.speed_bound),
      verify::exact_rational(k.rho_max),
      0.0,
      k.activation_range};
  const CGAL::Gmpq closest = verify::activation_closest_distance(kq, verify::exact_rational(ps.Ts));
  const CGAL::Gmpq two_R = CGAL::Gmpq(2) * verify::exact_rational(k.condition.R);
  out.holds = closest >= two_R;
  out.margin = CGAL::to_interval(closest * closest - two_R * two_R).first;
  // The prover on the claim itself just above r*, the witness search just below.
  verify::Claim above = claim;
  above.constants.activation_range = out.smallest_safe + resolution;
  const ProverResult proved = prove(above, po);
  out.above = proved.status;
  out.boxes = proved.boxes;
  verify::Claim below = claim;
  below.constants.activation_range = out.smallest_safe - resolution;
  verify::FalsifierOptions fo;
  fo.budget = falsifier_budget;
  fo.seed = seed;
  fo.threads = 1;
  const verify::ClaimResult found = verify::falsify(below, fo);
  out.below =
      found.verdict == verify::Verdict::falsified && found.exact ? ProofStatus::falsified : ProofStatus::unknown;
  return out;
}

}  // namespace relsafe::certify
