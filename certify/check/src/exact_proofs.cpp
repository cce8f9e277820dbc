#include "exact_proofs.hpp"

#include <algorithm>
#include <array>
#include <vector>

#include "relsafe/core/conditions.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/verify/claim_functions.hpp"

#include "proof_parsing.hpp"
#include "rational_polynomial.hpp"

namespace relsafe::proofcheck {

namespace {

using Json = nlohmann::json;
using Poly = RationalPolynomial;

const Json& array_member(const Json& j, const char* key, const std::string& source) {
  const Json& a = member(j, key, source);
  if (!a.is_array()) throw InputError(source, key, "expected an array");
  return a;
}

/// The recorded margin (an exact rational, or null) against the one the proof establishes: a larger one is a
/// rejection. Sets out.margin to the established one.
std::optional<std::string> check_margin(const Json& proof, const mpq_class& established, ProofCheck& out,
                                        const std::string& source) {
  const Json& margin = member(proof, "margin", source);
  if (!margin.is_null() && rational_member(proof, "margin", source) > established)
    return "margin: the recorded margin exceeds the margin the proof establishes, " + text_of(established);
  out.margin = text_of(established);
  return std::nullopt;
}

using Box = std::array<std::array<mpq_class, 2>, 2>;  ///< [[lo_x, hi_x], [lo_y, hi_y]]
using Point = std::array<mpq_class, 2>;

Point read_point(const Json& j, const char* key, const std::string& source) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_string() || !j[1].is_string())
    throw InputError(source, key, "expected [x, y], exact rationals");
  return {parse_rational(j[0].get<std::string>(), source, key), parse_rational(j[1].get<std::string>(), source, key)};
}
mpq_class squared_norm(const Point& v) { return v[0] * v[0] + v[1] * v[1]; }

/// j[key] as a box; why not, when an axis has lo > hi.
std::optional<std::string> read_box(const Json& j, const char* key, Box& box, const std::string& source) {
  const Json& vb = array_member(j, key, source);
  if (vb.size() != 2) throw InputError(source, key, "expected [[lo_x, hi_x], [lo_y, hi_y]]");
  for (std::size_t i = 0; i < 2; ++i) {
    const Point axis = read_point(vb[i], key, source);
    box[i] = {axis[0], axis[1]};
    if (box[i][0] > box[i][1]) return std::string(key) + ": axis " + std::to_string(i) + " has lo > hi";
  }
  return std::nullopt;
}

/// The box's four corners, (lo|hi, lo|hi) in this order, each recorded with its |v|²: their |v|², or why not.
std::optional<std::string> check_corners(const Json& corners, const Box& box, std::array<mpq_class, 4>& norm2,
                                         const std::string& source) {
  for (std::size_t k = 0; k < 4; ++k) {
    const std::string name = "corner " + std::to_string(k);
    const Point corner{box[0][k / 2], box[1][k % 2]};
    if (k >= corners.size()) return name + ": missing (the box has four corners, (lo|hi, lo|hi) in this order)";
    if (read_point(member(corners[k], "v", source), "v", source) != corner)
      return name + ": not the box's corner (" + text_of(corner[0]) + ", " + text_of(corner[1]) + ")";
    norm2[k] = squared_norm(corner);
    if (rational_member(corners[k], "norm2", source) != norm2[k])
      return name + ": the recorded |v|^2 is not " + text_of(norm2[k]);
  }
  if (corners.size() != 4) return "corners: " + std::to_string(corners.size()) + " recorded, the box has 4";
  return std::nullopt;
}

/// assumption.kb_ball: U_ad is the box, the convex hull of its four corners, and the k_b ball is convex — so
/// U_ad lies in the ball iff every corner has |v|² ≤ k_b² (Assumption 1).
std::optional<std::string> check_kb_ball(const Json& proof, ProofCheck& out, const std::string& source) {
  const Json& inputs = member(proof, "inputs", source);
  const mpq_class kb = rational_member(inputs, "kb", source);
  if (sgn(kb) < 0) return "kb: the speed bound " + text_of(kb) + " is negative";
  Box box;
  if (auto why = read_box(inputs, "v_box", box, source)) return why;
  const mpq_class kb2 = kb * kb;
  if (rational_member(proof, "kb2", source) != kb2) return "kb2: the recorded kb^2 is not " + text_of(kb2);
  std::array<mpq_class, 4> norm2;
  if (auto why = check_corners(array_member(proof, "corners", source), box, norm2, source)) return why;
  for (std::size_t k = 0; k < 4; ++k)
    if (norm2[k] > kb2)
      return "corner " + std::to_string(k) + ": |v|^2 = " + text_of(norm2[k]) + " > kb^2 = " + text_of(kb2);
  return check_margin(proof, mpq_class(kb2 - *std::max_element(norm2.begin(), norm2.end())), out, source);
}

/// activation.range by its closed form (docs/theory.md, "Activation range"): inactive filters at a measured range
/// ≥ r_act leave the centres ≥ r_act − ε apart (ε = the noise's bound + the tags' lever), each robot moves at a
/// speed ≤ s whatever its heading, so over one T_s the distance stays ≥ r_act − ε − 2sT_s (triangle inequality):
/// the claim holds when r_act ≥ r* = 2R + ε + 2sT_s. ε and s are re-derived here: the lever is 0 for two tags per
/// robot symmetric about the centre with equal arms ≤ 2R/3, else the two arms' upper bounds (b² ≥ |tag|²) summed;
/// s ≥ k_b, or s² ≥ |v|² at every corner of U_ad (both robots' box: the box is their convex hull, |·| convex).
std::optional<std::string> check_activation(const Json& proof, ProofCheck& out, const std::string& source) {
  const Json& in = member(proof, "inputs", source);
  const mpq_class R = rational_member(in, "R", source), r_act = rational_member(in, "activation_range", source);
  const mpq_class Ts = rational_member(in, "Ts", source), kb = rational_member(in, "kb", source);
  if (sgn(R) < 0 || sgn(Ts) < 0 || sgn(kb) < 0) return "inputs: R, Ts and kb must be >= 0";
  Box box;
  if (auto why = read_box(in, "v_box", box, source)) return "inputs: " + *why;
  std::array<std::vector<Point>, 2> tags;
  for (std::size_t i = 0; i < 2; ++i) {
    const char* key = i == 0 ? "tags1" : "tags2";
    for (const Json& t : array_member(in, key, source)) tags[i].push_back(read_point(t, key, source));
  }
  // ε = noise + lever
  const Json& range_error = member(proof, "range_error", source);
  const mpq_class noise = rational_member(range_error, "noise", source);
  if (sgn(noise) < 0) return "range_error: the noise bound " + text_of(noise) + " is negative";
  const Json& lever = member(range_error, "lever", source);
  const std::string argument = text(lever, "argument", source);
  mpq_class lever_value = 0;
  if (argument == "symmetric-pairs") {
    if (tags[0].size() != 2 || tags[1].size() != 2) return "lever: symmetric pairs need two tags per robot";
    for (const auto& t : tags)
      if (t[0] != Point{-t[1][0], -t[1][1]}) return "lever: a robot's two tags are not symmetric about its centre";
    if (squared_norm(tags[0][0]) != squared_norm(tags[1][0])) return "lever: the robots' tag arms differ";
    if (9 * squared_norm(tags[0][0]) > 4 * R * R) return "lever: the tag arm exceeds 2R/3";
  } else if (argument == "shortest-arms") {
    const Json& arms = array_member(lever, "arms", source);
    for (std::size_t i = 0; i < 2; ++i) {
      const std::string piece = "lever: arm " + std::to_string(i);
      if (i >= arms.size()) return piece + ": missing (one per robot)";
      const Json& tag = member(arms[i], "tag", source);
      if (!tag.is_number_integer()) throw InputError(source, "tag", "expected a tag index");
      if (tag.get<long>() < 0 || tag.get<long>() >= static_cast<long>(tags[i].size()))
        return piece + ": robot " + std::to_string(i + 1) + " has no tag " + std::to_string(tag.get<long>());
      const mpq_class bound = rational_member(arms[i], "bound", source);
      if (sgn(bound) < 0 || bound * bound < squared_norm(tags[i][tag.get<std::size_t>()]))
        return piece + ": the bound " + text_of(bound) + " is below the tag's distance from the centre";
      lever_value += bound;
    }
    if (arms.size() != 2) return "lever: " + std::to_string(arms.size()) + " arms recorded, one per robot";
  } else {
    throw InputError(source, "argument", "expected symmetric-pairs or shortest-arms, got '" + argument + "'");
  }
  if (rational_member(lever, "value", source) != lever_value)
    return "lever: the recorded lever is not " + text_of(lever_value) + " (" + argument + ")";
  const mpq_class eps = noise + lever_value;
  if (rational_member(range_error, "total", source) != eps)
    return "range_error: the recorded total is not noise + lever = " + text_of(eps);
  // s bounds every admissible speed
  const Json& speed = member(proof, "speed", source);
  const mpq_class s = rational_member(speed, "s", source);
  std::array<mpq_class, 4> norm2;
  if (auto why = check_corners(array_member(speed, "corners", source), box, norm2, source)) return "speed: " + *why;
  const mpq_class farthest = *std::max_element(norm2.begin(), norm2.end());
  if (sgn(s) < 0 || (s < kb && s * s < farthest))
    return "speed: s = " + text_of(s) + " is below kb and s^2 below the farthest corner's |v|^2 = " + text_of(farthest);
  // the closed form
  const mpq_class closest = r_act - eps - 2 * s * Ts, smallest_safe = 2 * R + eps + 2 * s * Ts;
  if (rational_member(proof, "closest_distance", source) != closest)
    return "closest_distance: r_act - eps - 2 s Ts is " + text_of(closest);
  if (rational_member(proof, "smallest_safe", source) != smallest_safe)
    return "smallest_safe: r* = 2R + eps + 2 s Ts is " + text_of(smallest_safe);
  if (r_act < smallest_safe)
    return "closed form: r_act = " + text_of(r_act) + " < r* = 2R + eps + 2 s Ts = " + text_of(smallest_safe);
  return check_margin(proof, mpq_class(closest * closest - 4 * R * R), out, source);
}

/// assumption.weights: w1 + w2 = 1 exactly.
std::optional<std::string> check_weights(const Json& proof, ProofCheck& out, const std::string& source) {
  const Json& inputs = member(proof, "inputs", source);
  const mpq_class w1 = rational_member(inputs, "w1", source), w2 = rational_member(inputs, "w2", source);
  const mpq_class sum = w1 + w2;
  if (rational_member(proof, "sum", source) != sum) return "sum: the recorded w1 + w2 is not " + text_of(sum);
  if (sum != 1) return "sum: w1 + w2 = " + text_of(sum) + ", not 1";
  return check_margin(proof, mpq_class(0), out, source);
}

/// sup P(r > t) over the laws of r ≥ 0 with E r = m1, E r² = m2 (m1² ≤ m2): 1 below m1, Markov's m1/t below
/// m2/m1, Cantelli's σ²/(σ² + (t − m1)²) above (markov.hpp's worst_case_tail); nonincreasing in t.
mpq_class worst_case_tail(const mpq_class& m1, const mpq_class& m2, const mpq_class& t, std::string& regime) {
  if (t < m1) {
    regime = "all mass above t";
    return 1;
  }
  const mpq_class var = m2 - m1 * m1;
  if (sgn(m1) > 0 && t < m2 / m1) {
    regime = "Markov (mean only)";
    return m1 / t;
  }
  if (sgn(var) == 0) {
    regime = "point mass at E|e|";
    return 0;
  }
  regime = "Cantelli (two-point)";
  const mpq_class d = t - m1;
  return var / (var + d * d);
}

/// thm6.markov (the proof of Theorem 6, (5.11)-(5.17)): Γ₁(r) = k_b r + wα(r² + 4Rr) is ≥ 0 and nondecreasing on
/// r = ‖e‖ ≥ 0, so Markov's inequality gives P(Γ₁ > z) ≤ P(Γ₁ > z*) ≤ E Γ₁ / z* = η/2 for every z ≥ z* = (2/η) E Γ₁.
/// The margin: Γ₁(r_lo) ≤ z* puts the event Γ₁ > z* inside ‖e‖ > r_lo, whose worst-case probability bounds it.
std::optional<std::string> check_markov(const Json& proof, ProofCheck& out, const std::string& source) {
  const FileConstants f = read_constants(proof, source);
  const ConditionParams<mpq_class>& c = f.k.condition;
  const mpq_class wa = c.w * c.alpha;
  if (sgn(c.kb) < 0 || sgn(wa) < 0 || sgn(c.R) < 0)
    return "Gamma1: needs kb >= 0, w alpha >= 0 and R >= 0 (Gamma1 >= 0 and nondecreasing in |e|)";
  if (sgn(c.eta) <= 0) return "eta: the risk eta is not > 0";
  if (sgn(c.m1) < 0 || c.m1 * c.m1 > c.m2) return "moments: no law of |e| >= 0 has E|e| = m1, E|e|^2 = m2";
  const mpq_class expected = thm6_expected_gamma1(c.m1, c.m2, c);  // (5.17)'s E Γ₁
  if (rational_member(proof, "expected_gamma1", source) != expected)
    return "expected_gamma1: E Gamma1 = kb m1 + w alpha (m2 + 4 R m1) is " + text_of(expected);
  if (sgn(expected) <= 0) return "expected_gamma1: E Gamma1 is not > 0";
  const mpq_class z = 2 / c.eta * expected;
  if (rational_member(proof, "z_star", source) != z) return "z_star: (2/eta) E Gamma1 is " + text_of(z);
  const mpq_class markov = expected / z;
  if (rational_member(proof, "markov_bound", source) != markov || markov != c.eta / 2)
    return "markov_bound: E Gamma1 / z* is " + text_of(markov) + " (eta/2 = " + text_of(mpq_class(c.eta / 2)) + ")";
  const Json& r = member(proof, "r_threshold", source);
  const mpq_class r_lo = hex_value(member(r, "lo", source), source, "lo");
  const mpq_class r_hi = hex_value(member(r, "hi", source), source, "hi");
  if (sgn(r_lo) < 0 || r_lo > r_hi) return "r_threshold: needs 0 <= lo <= hi";
  if (thm6_gamma1(r_lo, c) > z) return "r_threshold: Gamma1(lo) > z*, so lo is not below the threshold";
  if (thm6_gamma1(r_hi, c) < z) return "r_threshold: Gamma1(hi) < z*, so hi is not above the threshold";
  std::string regime;
  const mpq_class sup = worst_case_tail(c.m1, c.m2, r_lo, regime);
  const Json& worst = member(proof, "worst_case", source);
  if (rational_member(worst, "sup_at_r_lo", source) != sup)
    return "worst_case: sup P(|e| > lo) is " + text_of(sup) + " (" + regime + ")";
  if (text(worst, "regime", source) != regime) return "worst_case: the regime at lo is " + regime;
  return check_margin(proof, mpq_class(c.eta / 2 - sup), out, source);
}

/// The `*.decrease` claims' exact multipliers: wherever the hypotheses hold (each slack ≤ 0), violation =
/// Σ λ_i slack_i + A‖p̂‖² + B ≤ A‖p̂‖² + B ≤ max(B, Aρ² + B), since ‖p̂‖² ∈ [0, ρ²] by the disc hypothesis.
std::optional<std::string> check_exact_multipliers(const Json& proof, ProofCheck& out, const std::string& source) {
  const auto id = verify::claim_from_name(out.claim);
  const int n = id ? verify::claim_dimension(*id) : 0;
  if (n < 2 || n > Poly::kVars)
    throw InputError(source, "claim", "expected a pointwise claim of 2 to 8 coordinates, got '" + out.claim + "'");
  const FileConstants f = read_constants(proof, source);
  std::array<Poly, Poly::kVars> x;
  for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = Poly::variable(i);
  verify::ClaimValues<Poly> v;
  try {
    v = verify::evaluate_claim<Poly>(*id, f.k.cast<Poly>(), f.options, x.data());
  } catch (const NotPolynomial& e) {
    return std::string(e.what());
  }
  auto hypothesis = [&](const Json& j, const char* key, const std::string& piece) -> std::optional<std::string> {
    const Json& h = member(j, key, source);
    if (!h.is_number_integer()) throw InputError(source, key, "expected a hypothesis index");
    if (h.get<long>() < 0 || h.get<long>() >= v.num_hypotheses)
      return piece + ": hypothesis " + std::to_string(h.get<long>()) + " does not exist";
    if (v.hypotheses[h.get<std::size_t>()].by_construction)
      return piece + ": hypothesis " + std::to_string(h.get<long>()) + " holds by construction";
    return std::nullopt;
  };
  auto slack = [&](const Json& j, const char* key) {
    const verify::Sides<Poly>& h = v.hypotheses[member(j, key, source).get<std::size_t>()];
    return h.lhs - h.rhs;
  };
  // violation − Σ λ_i slack_i
  Poly remainder = v.conclusion.lhs - v.conclusion.rhs;
  const Json& multipliers = array_member(proof, "multipliers", source);
  for (std::size_t k = 0; k < multipliers.size(); ++k) {
    const Json& m = multipliers[k];
    const std::string piece = "multiplier " + std::to_string(k);
    if (auto why = hypothesis(m, "hypothesis", piece)) return why;
    const verify::Sides<Poly>& h = v.hypotheses[member(m, "hypothesis", source).get<std::size_t>()];
    if (text(m, "hypothesis_name", source) != h.name) return piece + ": the hypothesis is '" + h.name + "'";
    const mpq_class lambda = rational_member(m, "lambda", source);
    if (sgn(lambda) < 0) return piece + " ('" + h.name + "'): lambda < 0";
    remainder -= Poly(lambda) * slack(m, "hypothesis");
  }
  const mpq_class rho2 = f.k.rho_max * f.k.rho_max;
  const Poly norm2 = x[0] * x[0] + x[1] * x[1];
  if (auto why = hypothesis(proof, "disc_hypothesis", "disc_hypothesis")) return why;
  if (!(slack(proof, "disc_hypothesis") == norm2 - Poly(rho2)))
    return "disc_hypothesis: the hypothesis is not |p_hat|^2 <= rho_max^2";
  const Json& ab = member(proof, "remainder", source);
  const mpq_class A = rational_member(ab, "A", source), B = rational_member(ab, "B", source);
  if (const Poly gap = remainder - (Poly(A) * norm2 + Poly(B)); !gap.is_zero())
    return "remainder: violation - sum lambda_i slack_i - (A |p_hat|^2 + B) is not 0 identically (" +
           std::to_string(gap.terms().size()) + " terms remain)";
  const mpq_class at_rim = A * rho2 + B;
  const mpq_class max = at_rim > B ? at_rim : B;
  if (rational_member(proof, "remainder_max", source) != max)
    return "remainder_max: max(B, A rho_max^2 + B) is " + text_of(max);
  if (sgn(max) > 0) return "remainder_max: max(B, A rho_max^2 + B) = " + text_of(max) + " > 0";
  return check_margin(proof, mpq_class(-max), out, source);
}

/// R = xᵀAx + c with A diagonally dominant and a non-positive diagonal — negative semidefinite by Gershgorin
/// (xᵀAx ≤ Σ_j x_j²(A_jj + Σ_{k≠j}|A_jk|) ≤ 0) — so R ≤ c everywhere. Returns why not.
std::optional<std::string> negative_semidefinite_plus_constant(const Poly& R) {
  std::array<mpq_class, Poly::kVars> d;
  std::array<std::array<mpq_class, Poly::kVars>, Poly::kVars> o;
  for (const auto& [e, c] : R.terms()) {
    int degree = 0, j = -1, k = -1;
    for (int i = 0; i < Poly::kVars; ++i) {
      degree += e[static_cast<std::size_t>(i)];
      if (e[static_cast<std::size_t>(i)] == 2) j = k = i;
      if (e[static_cast<std::size_t>(i)] == 1) (j < 0 ? j : k) = i;
    }
    if (degree == 0) continue;
    if (degree != 2) return "a term of degree " + std::to_string(degree) + " remains (only 0 and 2 may)";
    const auto uj = static_cast<std::size_t>(j), uk = static_cast<std::size_t>(k);
    if (j == k) d[uj] = c;
    else o[uj][uk] = o[uk][uj] = c / 2;
  }
  for (std::size_t j = 0; j < d.size(); ++j) {
    mpq_class radius = 0;
    for (std::size_t k = 0; k < d.size(); ++k)
      if (k != j) radius += abs(o[j][k]);
    if (sgn(d[j]) > 0 || -d[j] < radius)
      return "its quadratic form is not diagonally dominant with a non-positive diagonal (coordinate " +
             std::to_string(j) + ")";
  }
  return std::nullopt;
}

/// lipschitz.linear by the difference quotient: h(p) − h(q) = (p − q)ᵀg identically with g = ∇h((p + q)/2) (the
/// core's h and gradient); |h(p) − h(q)| ≤ ‖p − q‖‖g‖ (Cauchy–Schwarz); ‖g‖² − γ_h² − Σ λ_i slack_i = xᵀAx + c
/// with A negative semidefinite and c ≤ 0, so ‖g‖ ≤ γ_h wherever the hypotheses hold. The conclusion's two
/// sides are read from the claim's function on both branches of |·|, with the symbol d = ‖p − q‖.
std::optional<std::string> check_difference_quotient(const Json& proof, verify::ClaimId id, const FileConstants& f,
                                                     ProofCheck& out, const std::string& source) {
  if (verify::claim_form(id) != verify::ClaimForm::lipschitz_linear)
    return "argument: the difference quotient is for lipschitz.linear";
  std::array<Poly, Poly::kVars> x;
  for (int i = 0; i < Poly::kVars; ++i) x[static_cast<std::size_t>(i)] = Poly::variable(i);
  const verify::ClaimConstants<Poly> k = f.k.cast<Poly>();
  const Vec2T<Poly> p(x[0], x[1]), q(x[2], x[3]), pq(x[0] - x[2], x[1] - x[3]);
  const Poly& distance = x[4];  // the symbol d = ‖p − q‖ ≥ 0
  const Poly dh = barrier_h(p, k.condition.R) - barrier_h(q, k.condition.R);
  const Vec2T<Poly> g = J_barrier_h_p(Vec2T<Poly>((x[0] + x[2]) / Poly(2), (x[1] + x[3]) / Poly(2)));
  if (!(dh == pq(0) * g(0) + pq(1) * g(1)))
    return "difference quotient: h(p) - h(q) is not (p - q)^T grad h((p + q)/2) identically";
  verify::ClaimValues<Poly> v;
  for (const int sign : {1, -1}) {
    SymbolRules rules;
    rules.roots.emplace_back(verify::squared_norm(pq), distance);
    rules.nonnegative.push_back(Poly(sign) * dh);
    try {
      const RulesScope scope(rules);
      v = verify::evaluate_claim<Poly>(id, k, f.options, x.data());
    } catch (const NotPolynomial& e) {
      return "conclusion: " + std::string(e.what());
    }
    if (!(v.conclusion.lhs == Poly(sign) * dh) || !(v.conclusion.rhs == k.condition.gamma_h * distance))
      return "conclusion: the claim's conclusion is not |h(p) - h(q)| <= gamma_h |p - q|";
  }
  const mpq_class& gamma_h = f.k.condition.gamma_h;
  if (sgn(gamma_h) < 0) return "gamma_h: negative";
  Poly R = verify::squared_norm(g) - Poly(mpq_class(gamma_h * gamma_h));
  const Json& multipliers = array_member(proof, "multipliers", source);
  for (std::size_t m = 0; m < multipliers.size(); ++m) {
    const std::string piece = "multiplier " + std::to_string(m);
    const Json& h = member(multipliers[m], "hypothesis", source);
    if (!h.is_number_integer()) throw InputError(source, "hypothesis", "expected a hypothesis index");
    if (h.get<long>() < 0 || h.get<long>() >= v.num_hypotheses || v.hypotheses[h.get<std::size_t>()].by_construction)
      return piece + ": hypothesis " + std::to_string(h.get<long>()) + " is not one the multiplier may be on";
    const verify::Sides<Poly>& hyp = v.hypotheses[h.get<std::size_t>()];
    if (text(multipliers[m], "hypothesis_name", source) != hyp.name)
      return piece + ": the hypothesis is '" + hyp.name + "'";
    const mpq_class lambda = rational_member(multipliers[m], "lambda", source);
    if (sgn(lambda) < 0) return piece + " ('" + hyp.name + "'): lambda < 0";
    R -= Poly(lambda) * (hyp.lhs - hyp.rhs);
  }
  if (auto why = negative_semidefinite_plus_constant(R))
    return "remainder: |g|^2 - gamma_h^2 - sum lambda_i slack_i: " + *why;
  if (rational_member(proof, "constant", source) != R.constant())
    return "constant: the remainder's constant is " + text_of(R.constant());
  if (sgn(R.constant()) > 0) return "constant: " + text_of(R.constant()) + " > 0";
  return check_margin(proof, mpq_class(0), out, source);
}

/// An everywhere claim by the shrunk norm. v is eliminated with the claim's own hypotheses: violation = slack_F +
/// eᵀv + G₀ identically (F's half-plane and the conclusion's differ by e in a), so violation ≤ G = G₀ + r k_b by
/// ‖e‖ ≤ r, ‖v‖ ≤ k_b (Cauchy–Schwarz). Then, on every case of the condition's max (split depth first on the
/// sign of its difference, the branch a ≤ b first) with the symbol n = ‖p̂‖: G ≤ 0 by a negative semidefinite
/// quadratic G − λ(‖e‖² − r²) with constant ≤ 0, or, on the branch n − r ≥ 0 with r > 0, by the identity
/// r n G = W(−‖n e + r p̂‖² + n(n − r)(‖e‖² − r²)) modulo n² = ‖p̂‖², W ≥ 0 (each factor of known sign).
std::optional<std::string> check_shrunk_norm(const Json& proof, verify::ClaimId id, const FileConstants& f,
                                             ProofCheck& out, const std::string& source) {
  if (verify::claim_form(id) != verify::ClaimForm::everywhere)
    return "argument: the shrunk norm is for everywhere claims";
  std::array<Poly, Poly::kVars> x;
  for (int i = 0; i < Poly::kVars; ++i) x[static_cast<std::size_t>(i)] = Poly::variable(i);
  const verify::ClaimConstants<Poly> k = f.k.cast<Poly>();
  const Vec2T<Poly> p_hat(x[0], x[1]), e(x[2], x[3]), v_in(x[4], x[5]);
  const Poly& n = x[6];  // the symbol n = ‖p̂‖ ≥ 0
  const Poly radicand = verify::squared_norm(p_hat);
  const mpq_class& r = f.k.error_radius;
  const mpq_class& kb = f.k.speed_bound;
  if (sgn(r) <= 0 || sgn(kb) < 0) return "constants: the shrunk norm needs an error radius > 0 and a speed bound >= 0";
  const Poly e_ball = verify::squared_norm(e) - Poly(mpq_class(r * r));
  const Json& cases = array_member(proof, "cases", source);
  std::vector<std::vector<Poly>> pending{{}};
  std::size_t c = 0;
  while (!pending.empty()) {
    const std::vector<Poly> signs = pending.back();
    pending.pop_back();
    SymbolRules rules;
    rules.roots.emplace_back(radicand, n);
    rules.nonnegative = signs;
    verify::ClaimValues<Poly> v;
    try {
      const RulesScope scope(rules);
      v = verify::evaluate_claim<Poly>(id, k, f.options, x.data());
    } catch (const UndecidedMax& u) {
      if (signs.size() >= 3) return "cases: more than three nested branches";
      for (const int sign : {1, -1}) {
        std::vector<Poly> more = signs;
        more.push_back(Poly(sign) * u.difference);
        pending.push_back(std::move(more));
      }
      continue;
    } catch (const NotPolynomial& ex) {
      return "cases: " + std::string(ex.what());
    }
    const std::string piece = "case " + std::to_string(c);
    if (c >= cases.size()) return piece + ": missing (the condition's max splits into more cases)";
    const Json& data = cases[c++];
    // the hypotheses v is eliminated with: ‖e‖² ≤ r², ‖v‖² ≤ k_b² and F's half-plane
    bool has_e = false, has_v = false;
    std::optional<Poly> G0;
    const Poly violation = v.conclusion.lhs - v.conclusion.rhs;
    for (int i = 0; i < v.num_hypotheses; ++i) {
      const verify::Sides<Poly>& h = v.hypotheses[static_cast<std::size_t>(i)];
      if (h.by_construction) continue;
      const Poly slack = h.lhs - h.rhs;
      has_e = has_e || slack == e_ball;
      has_v = has_v || slack == verify::squared_norm(v_in) - Poly(mpq_class(kb * kb));
      const Poly rest = violation - slack - (e(0) * v_in(0) + e(1) * v_in(1));
      bool free_of_v = true;
      for (const auto& [ex, coefficient] : rest.terms()) free_of_v = free_of_v && ex[4] == 0 && ex[5] == 0;
      if (!G0 && free_of_v) G0 = rest;
    }
    if (!has_e || !has_v || !G0)
      return piece +
             ": the claim lacks |e|^2 <= r^2, |v|^2 <= kb^2 or a half-plane with violation - slack = e^T v + G0";
    const Poly G = (*G0 + Poly(mpq_class(r * kb))).reduced(6, radicand);
    const std::string bound = text(data, "bound", source);
    if (bound == "quadratic") {
      for (const auto& [ex, coefficient] : G.terms())
        if (ex[6] > 0) return piece + ": G involves |p_hat|, no quadratic bound applies";
      const mpq_class lambda = rational_member(data, "lambda", source);
      if (sgn(lambda) < 0) return piece + ": lambda < 0";
      const Poly R = G - Poly(lambda) * e_ball;
      if (auto why = negative_semidefinite_plus_constant(R)) return piece + ": G - lambda (|e|^2 - r^2): " + *why;
      if (rational_member(data, "constant", source) != R.constant())
        return piece + ": the constant is " + text_of(R.constant());
      if (sgn(R.constant()) > 0) return piece + ": the constant " + text_of(R.constant()) + " > 0";
    } else if (bound == "reverse-triangle") {
      if (signs.size() != 1 || !(signs[0] == n - Poly(r)))
        return piece + ": the reverse triangle inequality needs the branch |p_hat| - r >= 0";
      const mpq_class W = rational_member(data, "W", source);
      if (sgn(W) < 0) return piece + ": W < 0";
      const Vec2T<Poly> ne_rp(n * e(0) + Poly(r) * p_hat(0), n * e(1) + Poly(r) * p_hat(1));
      const Poly S = Poly(W) * (-verify::squared_norm(ne_rp) + n * (n - Poly(r)) * e_ball);
      if (!(Poly(r) * n * G - S).reduced(6, radicand).is_zero())
        return piece + ": r n G is not W (-|n e + r p_hat|^2 + n (n - r)(|e|^2 - r^2)) modulo n^2 = |p_hat|^2";
    } else {
      throw InputError(source, "bound", "expected quadratic or reverse-triangle, got '" + bound + "'");
    }
  }
  if (c != cases.size())
    return "cases: " + std::to_string(cases.size()) + " recorded, the condition's max splits into " + std::to_string(c);
  return check_margin(proof, mpq_class(0), out, source);
}

std::optional<std::string> check_attained_margin(const Json& proof, ProofCheck& out, const std::string& source) {
  const auto id = verify::claim_from_name(out.claim);
  if (!id || verify::claim_dimension(*id) == 0)
    throw InputError(source, "claim", "expected a pointwise claim id, got '" + out.claim + "'");
  const FileConstants f = read_constants(proof, source);
  const std::string argument = text(proof, "argument", source);
  if (argument == "difference-quotient") return check_difference_quotient(proof, *id, f, out, source);
  if (argument == "shrunk-norm") return check_shrunk_norm(proof, *id, f, out, source);
  throw InputError(source, "argument", "expected difference-quotient or shrunk-norm, got '" + argument + "'");
}

/// A proof file's name in the same directory: "<claim>.json", no path.
bool plain_file_name(const std::string& name) {
  return name.size() > 5 && name.compare(name.size() - 5, 5, ".json") == 0 && name[0] != '.' &&
         name.find_first_of("/\\") == std::string::npos;
}

/// `<family>.sampled` by its share lemmas (docs/theory.md, "Safety between samples"): each lemma is a proof of
/// `<family>.everywhere` checked as its own file — embedded, or a sibling file of the same directory named with its
/// size and FNV-1a 64 (checked once by the ProofDirectory) — with the hold time T ≥ Ts in its conclusion
/// 2T pᵀv ≤ w h(p) (the lemma is monotone in T: for pᵀv > 0 a smaller T only helps, for pᵀv ≤ 0 it holds as
/// w h(p) ≥ 0), or the everywhere form itself with α > 0 and 2αTs ≤ 1 (2Ts pᵀv ≤ pᵀv/α ≤ w h(p)); w ≥ 0. The lemmas
/// are the pair's: two with w1 + w2 = 1, or one with w = 1/2 (the robots' constants alike), each for the same R,
/// k_b and U_ad and an error radius at least the claim's; each lemma's condition exactly the claim's robot's (all
/// the claim's constants, w and γ included) or the other robot's (the constants the pair shares — α, η, M, Ṁ, γ_h,
/// m1, m2 — the claim's, its w and γ the recorded `other_robot`'s, whose w and the claim's sum to 1), and both
/// robots' among them. Their sum gives h(p(τ)) ≥ 0 on [0, Ts] — the step the checker trusts.
std::optional<std::string> check_share_lemmas(const Json& proof, ProofCheck& out, const std::string& source,
                                              ProofDirectory* directory) {
  const auto id = verify::claim_from_name(out.claim);
  if (!id || verify::claim_form(*id) != verify::ClaimForm::sampled)
    throw InputError(source, "claim", "expected <family>.sampled for the method share-lemmas, got '" + out.claim + "'");
  const FileConstants own = read_constants(proof, source);
  const mpq_class& Ts = own.Ts;
  const ConditionParams<mpq_class>& claim = own.k.condition;
  // The other robot's constants that differ per robot (ParameterSet::condition_params): without them the other
  // lemma's w and γ could be this robot's, a pairing that is unsound when the other robot's γ is larger.
  if (!proof.contains("other_robot"))
    return "other_robot: missing (a file written before the other robot's w and gamma were recorded): its lemma "
           "cannot be confirmed to be the other robot's; write the proofs again (relsafe certify --proof)";
  const Json& other_robot = member(proof, "other_robot", source);
  if (!other_robot.is_object()) throw InputError(source, "other_robot", "expected the other robot's {w, gamma}");
  ConditionParams<mpq_class> other = claim;  // the pair shares the rest
  other.w = rational_member(other_robot, "w", source);
  other.gamma = rational_member(other_robot, "gamma", source);
  if (claim.w + other.w != 1)
    return "other_robot: its w " + text_of(other.w) + " and the claim's " + text_of(claim.w) + " do not sum to 1";
  const Json& lemmas = array_member(proof, "lemmas", source);
  if (lemmas.empty() || lemmas.size() > 2)
    return "lemmas: " + std::to_string(lemmas.size()) + " recorded, 1 or 2 expected";
  const auto rejected_lemma = [](const std::string& named, const ProofCheck& sub) {
    return named + ": " + (sub.verdict == ProofVerdict::not_checkable ? "not checkable " : "") +
           (sub.box ? "at box " + std::to_string(*sub.box) + ": " : "") + sub.reason;
  };
  mpq_class shares = 0;
  bool owns = false, others = false;  // a lemma is the claim's robot's own; one is the other robot's
  for (std::size_t k = 0; k < lemmas.size(); ++k) {
    std::string piece = "lemma " + std::to_string(k), named = piece;  // named: with the sibling's or lemma's name
    Json lemma;                                                       // its claim and constants
    ProofCheck sub;
    if (lemmas[k].contains("file")) {  // a sibling file: its verdict, checked once by the directory
      const std::string name = text(lemmas[k], "file", source);
      const Json& bytes = member(lemmas[k], "bytes", source);
      if (!bytes.is_number_unsigned()) throw InputError(source, "bytes", "expected the sibling file's size in bytes");
      const std::string digest = text(lemmas[k], "fnv1a64", source);
      piece = named = piece + " (" + name + ")";
      if (!plain_file_name(name)) return piece + ": not a proof file's name in this directory (<claim>.json)";
      if (!directory) return piece + ": a sibling file, and no proof directory to read it from";
      const ProofDirectory::File f = directory->file(name);
      if (!f.found) return piece + ": missing from the proof directory";
      if (f.bytes != bytes.get<std::size_t>() || f.fnv1a64 != digest)
        return piece + ": the file has " + std::to_string(f.bytes) + " bytes and FNV-1a 64 " + f.fnv1a64 +
               ", recorded " + std::to_string(bytes.get<std::size_t>()) + " and " + digest;
      sub = f.check;
      if (sub.verdict != ProofVerdict::valid) return rejected_lemma(named, sub);
      lemma = f.head;
    } else {
      lemma = lemmas[k];
    }
    const std::string lemma_claim = text(lemma, "claim", source);  // before an embedded lemma's check: no nesting
    const auto lemma_id = verify::claim_from_name(lemma_claim);
    if (!lemma_id || verify::claim_form(*lemma_id) != verify::ClaimForm::everywhere ||
        verify::claim_family(*lemma_id) != verify::claim_family(*id))
      return piece + ": " + lemma_claim + " is not the everywhere claim of " + out.claim + "'s family";
    if (!lemmas[k].contains("file")) {
      sub = check_proof(lemmas[k], source + " (" + piece + ")", directory);
      named = piece + " (" + sub.claim + ")";
    }
    if (sub.verdict != ProofVerdict::valid) return rejected_lemma(named, sub);
    out.boxes += sub.boxes;
    const FileConstants f = read_constants(lemma, source);
    const ConditionParams<mpq_class>& c = f.k.condition;
    if (c.R != own.k.condition.R || c.kb != own.k.condition.kb || f.k.speed_bound != own.k.speed_bound)
      return piece + ": its R or kb is not the claim's";
    if (c.alpha != claim.alpha || c.eta != claim.eta || c.M != claim.M || c.Mdot != claim.Mdot ||
        c.gamma_h != claim.gamma_h || c.m1 != claim.m1 || c.m2 != claim.m2)
      return piece + ": its alpha, eta, M, Mdot, gamma_h, m1 or m2 is not the claim's (the pair shares them)";
    const bool is_own = c.w == claim.w && c.gamma == claim.gamma;  // the rest checked above
    const bool is_other = c.w == other.w && c.gamma == other.gamma;
    if (!is_own && !is_other)
      return piece + ": its w = " + text_of(c.w) + " and gamma = " + text_of(c.gamma) +
             " are neither the claim's robot's (w = " + text_of(claim.w) + ", gamma = " + text_of(claim.gamma) +
             ") nor the other robot's (other_robot: w = " + text_of(other.w) + ", gamma = " + text_of(other.gamma) +
             ")";
    owns = owns || is_own;
    others = others || is_other;
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        if (f.v_box[i][j] != own.v_box[i][j]) return piece + ": its v_box is not the claim's";
    if (f.k.error_radius < own.k.error_radius)
      return piece + ": its error radius " + text_of(f.k.error_radius) + " is below the claim's " +
             text_of(own.k.error_radius);
    if (sgn(c.w) < 0) return piece + ": the share w is negative";
    if (f.k.share_hold_time > 0.0) {
      if (mpq_class(f.k.share_hold_time) < Ts)
        return piece + ": proved for the hold time " + text_of(mpq_class(f.k.share_hold_time)) +
               " < Ts = " + text_of(Ts);
    } else if (sgn(c.alpha) <= 0 || 2 * c.alpha * Ts > 1) {
      return piece + ": the everywhere form covers the hold time Ts only when 2 alpha Ts <= 1";
    }
    shares += c.w;
  }
  if (shares != (lemmas.size() == 2 ? mpq_class(1) : mpq_class(1, 2)))
    return "lemmas: the shares sum to " + text_of(shares) + ", not the pair's (w1 + w2 = 1, or one lemma with w = 1/2)";
  if (!owns) return "lemmas: none is the claim's robot's own (its w and gamma the claim's)";
  if (!others) return "lemmas: none is the other robot's (its w and gamma other_robot's)";
  return check_margin(proof, mpq_class(0), out, source);
}

}  // namespace

std::optional<ProofCheck> check_exact_proof(const nlohmann::json& proof, ProofCheck out, const std::string& source,
                                            ProofDirectory* directory) {
  std::optional<std::string> why;
  if (out.method == "assumption") {
    if (out.claim == "assumption.kb_ball") why = check_kb_ball(proof, out, source);
    else if (out.claim == "assumption.weights") why = check_weights(proof, out, source);
    else
      throw InputError(source, "claim", "expected assumption.kb_ball or assumption.weights for the method assumption");
  } else if (out.method == "markov") {
    if (out.claim != "thm6.markov") throw InputError(source, "claim", "expected thm6.markov for the method markov");
    why = check_markov(proof, out, source);
  } else if (out.method == "exact-multipliers") {
    why = check_exact_multipliers(proof, out, source);
  } else if (out.method == "attained-margin") {
    why = check_attained_margin(proof, out, source);
  } else if (out.method == "share-lemmas") {
    why = check_share_lemmas(proof, out, source, directory);
  } else if (out.method == "closed-form") {
    if (out.claim != "activation.range")
      throw InputError(source, "claim", "expected activation.range for the method closed-form");
    why = check_activation(proof, out, source);
  } else {
    return std::nullopt;
  }
  if (why) {
    out.verdict = ProofVerdict::rejected;
    out.reason = *why;
    out.margin.reset();
  } else {
    out.verdict = ProofVerdict::valid;
  }
  return out;
}

}  // namespace relsafe::proofcheck
