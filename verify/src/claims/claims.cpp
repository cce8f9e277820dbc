#include "relsafe/verify/claims.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "relsafe/sim/input_text.hpp"
#include "relsafe/sim/scenario.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>

namespace relsafe::verify {

namespace {

// (new claims go at the end: a claim's witness-search seed depends on its place here, claim_seed)
constexpr std::array<ClaimId, 26> kIds{
    ClaimId::lipschitz_linear,     ClaimId::lipschitz_squared,     ClaimId::thm5_inclusion,
    ClaimId::cor1_boundary,        ClaimId::cor1_everywhere,       ClaimId::prop1_boundary,
    ClaimId::prop1_everywhere,     ClaimId::prop2_boundary,        ClaimId::prop2_everywhere,
    ClaimId::thm5_boundary,        ClaimId::thm5_everywhere,       ClaimId::thm6_boundary,
    ClaimId::thm6_everywhere,      ClaimId::thm6_markov,           ClaimId::thm5_decrease,
    ClaimId::thm5_decay_boundary,  ClaimId::thm5_decay_everywhere, ClaimId::thm5_decay_decrease,
    ClaimId::cor1_sampled,         ClaimId::prop1_sampled,         ClaimId::prop2_sampled,
    ClaimId::thm5_sampled,         ClaimId::thm6_sampled,          ClaimId::activation_range,
    ClaimId::centralized_boundary, ClaimId::centralized_everywhere};

const ClaimRow& row(ClaimId id) { return claim_row(id); }

/// The condition of a family in words, with its equation.
std::string family_condition_text(Family f) {
  switch (f) {
    case Family::cor1: return "Corollary 1's condition (4.5), p_hat^T v <= w alpha (|p_hat|^2 - 4R^2),";
    case Family::prop1:
      return "Proposition 1's condition, p_hat^T v + gamma kb <= w alpha (max{|p_hat| - gamma, 0}^2 - 4R^2),";
    case Family::prop2:
      return "Proposition 2's condition, p_hat^T v + gamma kb <= w alpha (|p_hat|^2 - 4R^2 - 4R gamma - gamma^2),";
    case Family::thm5:
      return "Theorem 5's condition (4.12), p_hat^T v <= w alpha h(p_hat) - 2 alpha gamma_h M^2 - 2 gamma_h M Mdot,";
    case Family::thm5_decay:
      return "the condition Theorem 5's proof needs, p_hat^T v <= w alpha h(p_hat) - alpha gamma_h M^2 - gamma_h M Mdot,";
    case Family::thm6:
      return "Theorem 6's PrCBF condition (5.17), p_hat^T v + (2/eta)(kb E|e| + w alpha E[|e|^2 + 4R|e|]) <= "
             "w alpha (|p_hat|^2 - 4R^2),";
    case Family::centralized:
      return "Theorem 4's centralized condition (4.3) for the pair, p12^T v1 + p21^T v2 <= alpha h(p_hat), with robot 2 "
             "mirrored (frames aligned, p21 = -p_hat, v2 = -v: 2 p_hat^T v <= alpha h(p_hat)),";
    case Family::none: break;
  }
  return "";
}

std::string error_bound_text(Family f) {
  if (f == Family::thm5 || f == Family::thm5_decay) return "|e| <= M (the ISS bound (4.7))";
  if (f == Family::thm6) return "|e| <= gamma (the deterministic form of Assumption 2's bound)";
  return "|e| <= gamma (Assumption 1)";
}

std::string statement_of(ClaimId id) {
  const ClaimRow& r = row(id);
  switch (r.form) {
    case ClaimForm::lipschitz_linear:
      return "h(p) = |p|^2 - 4R^2 (4.1) is Lipschitz on D = {|p| <= rho_max} with the set's constant gamma_h: "
             "|h(p) - h(q)| <= gamma_h |p - q| for all p, q in D (Section 2.4.1).";
    case ClaimForm::lipschitz_squared:
      return "h (4.1) satisfies the squared bound used to justify (4.10)-(4.11): |h(p) - h(p_hat)| <= gamma_h "
             "|p - p_hat|^2 for all p, p_hat in D.";
    case ClaimForm::inclusion:
      return "The set inclusion behind Theorem 5: if |p - p_hat| <= M and p_hat is in C_hat (4.11), i.e. "
             "h(p_hat) - gamma_h M_d1^2 - gamma_h M_d2^2 >= 0 with M_d1 = M_d2 = M, then p is in C (4.2), "
             "i.e. h(p) >= 0 (all points in D).";
    case ClaimForm::boundary:
      return fmt::format(
          "{} applied at the estimate keeps C forward invariant at its boundary (Nagumo): if |p| = 2R, {}, v is "
          "in U_ad with |v| <= kb (Assumption 1), p and p_hat = p - e are in D, and {} admits v at p_hat, then "
          "p^T v <= 0 (4.19).",
          family_name(r.family), error_bound_text(r.family), family_condition_text(r.family));
    case ClaimForm::everywhere:
      if (r.family == Family::centralized)
        return fmt::format(
            "centralized applied at the estimate implies it at the truth (Theorem 4 assumes the true state): if {}, v "
            "is in U_ad with |v| <= kb (Assumption 1), p and p_hat = p - e are in D, and {} admits v at p_hat, then "
            "2 p^T v <= alpha (|p|^2 - 4R^2), (4.3) at the truth.",
            error_bound_text(r.family), family_condition_text(r.family));
      return fmt::format(
          "{} applied at the estimate implies Corollary 1's condition at the truth: if {}, v is in U_ad with "
          "|v| <= kb (Assumption 1), p and p_hat = p - e are in D, and {} admits v at p_hat, then p^T v <= w "
          "alpha (|p|^2 - 4R^2) (4.5).",
          family_name(r.family), error_bound_text(r.family), family_condition_text(r.family));
    case ClaimForm::decrease:
      return fmt::format(
          "The derivative step of Theorem 5's proof: if robot 1's input v1 and robot 2's input v2 satisfy {} with "
          "shares w and 1 - w at the estimates p_hat (in D) and -p_hat (robot 2's frame aligned with robot 1's), "
          "v_i in U_ad with |v_i| <= kb, and one ISS bound M, Mdot for both, then H (4.10) = h(p_hat) - 2 gamma_h "
          "M^2 satisfies dH/dt >= -2 alpha H, where dH/dt = -2(p_hat^T v1 - p_hat^T v2) - 4 gamma_h M Mdot.",
          family_condition_text(r.family));
    case ClaimForm::sampled:
      return fmt::format(
          "Safety between samples: both robots compute their input at the sample with {} at their own estimates "
          "(robot 1 at p_hat with share w, robot 2 at -p_hat with share 1 - w, frames aligned, {}, v_i in U_ad with "
          "|v_i| <= kb) and hold it for tau in [0, Ts]; if the truth p = p_hat + e is in C (h(p) >= 0) and p, p_hat "
          "are in D, the relative position p(tau) = p + tau (v2 - v1) keeps h(p(tau)) >= 0: the distance stays >= 2R "
          "over the hold (here v2 = -v1: the mirrored pair).",
          family_condition_text(r.family), error_bound_text(r.family));
    case ClaimForm::activation:
      return "The activation range leaves room: if at a sample the smallest measured range is not below r_act "
             "(safety.activation_range), the range error being at most eps (the range noise's bound plus the tags' "
             "lever), the filters stay inactive and both robots may hold any input v_i in U_ad with |v_i| <= kb for "
             "tau in [0, Ts], at any headings and yaw rates; then the true distance stays >= 2R (h(p(tau)) >= 0) "
             "until the next sample, where the filter acts. The relative position moves at a rate |u| <= 2s, s the "
             "largest admissible speed; p = (rho, 0) by rotation invariance.";
    case ClaimForm::markov:
      return "Theorem 6's Markov step (proof of (5.7)): under the PrCBF constraint (5.17), P(Gamma_1 > z) <= eta/2 "
             "for every error distribution with E|e| = m1 and E|e|^2 = m2, where Gamma_1 = kb|e| + w alpha (|e|^2 + "
             "4R|e|) and z = w alpha (|p_hat|^2 - 4R^2) - p_hat^T v (5.11).";
  }
  return "";
}

std::vector<Variable> variables_of(ClaimId id, const ParameterSet& ps, const ClaimConstants<double>& k) {
  const ClaimBox<double> box = claim_domain(id, k, ps.limits.v.lo, ps.limits.v.hi, ps.Ts);
  const char* v_meaning = "U_ad intersected with [-kb, kb]";
  const char* e_meaning = "[-r, r], r the error radius";
  std::vector<std::pair<std::string, const char*>> named;
  auto point = [&](const char* name) {
    named.emplace_back(fmt::format("{}.x", name), "[-rho_max, rho_max]");
    named.emplace_back(fmt::format("{}.y", name), "[-rho_max, rho_max]");
  };
  auto pair = [&](const char* name, const char* what) {
    named.emplace_back(fmt::format("{}.x", name), what);
    named.emplace_back(fmt::format("{}.y", name), what);
  };
  switch (claim_form(id)) {
    case ClaimForm::boundary:
      named.emplace_back("c", "circle chart: p = circle_point(c, 2R), |p| = 2R exactly for rational c");
      pair("e", e_meaning), pair("v", v_meaning);
      break;
    case ClaimForm::everywhere: point("p_hat"), pair("e", e_meaning), pair("v", v_meaning); break;
    case ClaimForm::inclusion: point("p_hat"), pair("e", e_meaning); break;
    case ClaimForm::decrease: point("p_hat"), pair("v1", v_meaning), pair("v2", v_meaning); break;
    case ClaimForm::sampled:
      point("p_hat"), pair("e", e_meaning), pair("v", v_meaning);
      named.emplace_back("tau", "[0, Ts]: time since the sample, inputs held");
      break;
    case ClaimForm::activation:
      named.emplace_back("rho", "[0, rho_max]: true centre distance at the sample, p = (rho, 0)");
      named.emplace_back("delta", "[-eps, eps]: smallest measured range minus the centre distance");
      pair("u", "[-2s, 2s]: rate of the relative position");
      named.emplace_back("tau", "[0, Ts]: time since the sample, filters inactive");
      break;
    case ClaimForm::lipschitz_linear:
    case ClaimForm::lipschitz_squared: point("p"), point("q"); break;
    case ClaimForm::markov: break;
  }
  assert(static_cast<int>(named.size()) == box.n);
  std::vector<Variable> out;
  for (int i = 0; i < box.n; ++i)
    out.push_back({named[static_cast<std::size_t>(i)].first, box.lo[static_cast<std::size_t>(i)],
                   box.hi[static_cast<std::size_t>(i)], named[static_cast<std::size_t>(i)].second});
  return out;
}

}  // namespace

bool is_scenario_text(const std::string& text) {
  try {
    const YAML::Node root = YAML::Load(text);
    return root.IsMap() && root["params"].IsDefined() && (root["robots"].IsDefined() || root["swarm"].IsDefined());
  } catch (const YAML::Exception&) {
    return false;  // not YAML: load_parameter_set reports it with the file name
  }
}

ParameterSet load_parameter_set_or_scenario(const std::string& path, const ParameterSetChecks& checks) {
  const std::string text = read_input_file(path, "parameter set or scenario");
  if (!is_scenario_text(text)) return load_parameter_set(path, {}, checks);
  // A scenario's claims are those of its loop: inputs held for its T_s, with the filter's gain.
  const Scenario sc = parse_scenario(text, path).front();
  ParameterSet ps = sc.params;
  ps.Ts = sc.estimator.Ts;
  ps.activation_range = sc.filter.activation_range;
  if (sc.filter.sampled_data) ps.alpha = sampled_data_alpha(ps.alpha, ps.Ts);
  return ps;
}

std::vector<double> scenario_pair_shares(const std::string& path) {
  const std::string text = read_input_file(path, "parameter set or scenario");
  if (!is_scenario_text(text)) return {};
  const Scenario sc = parse_scenario(text, path).front();
  if (sc.swarm.shares.empty()) return {};
  std::vector<double> w;
  for (const PairShare& p : sc.swarm.shares) {
    w.push_back(p.w_ij);
    w.push_back(1.0 - p.w_ij);
  }
  const long long n = robot_count(sc), pairs = n * (n - 1) / 2;
  if (static_cast<long long>(sc.swarm.shares.size()) < pairs) {  // some pair takes safety.w (pair_share's rule)
    w.push_back(sc.params.w[0]);
    w.push_back(sc.params.w[1]);
  }
  std::sort(w.begin(), w.end());
  w.erase(std::unique(w.begin(), w.end()), w.end());
  return w;
}

std::span<const ClaimId> all_claim_ids() { return kIds; }

std::string claim_list() {
  std::string s;
  for (const auto& r : kClaims) {
    if (!s.empty()) s += ", ";
    s += r.name;
  }
  return s;
}

bool claim_needs_sqrt(ClaimId id) {
  const ClaimForm form = claim_form(id);
  return id == ClaimId::lipschitz_linear ||
         ((form == ClaimForm::boundary || form == ClaimForm::everywhere || form == ClaimForm::sampled) &&
          claim_family(id) == Family::prop1);
}

bool claim_is_smooth(ClaimId id) {
  // max{·, 0} in Proposition 1, |·| and √ in the Lipschitz claims are not differentiable everywhere.
  return !claim_needs_sqrt(id) && id != ClaimId::lipschitz_squared && id != ClaimId::thm6_markov;
}

ClaimConstants<double> claim_constants(ClaimId id, const ParameterSet& ps, int robot) {
  ClaimConstants<double> k{};
  k.condition = ps.condition_params(robot - 1);
  k.speed_bound = ps.kb;
  k.rho_max = ps.rho_max;
  const ClaimForm form = claim_form(id);
  const bool iss = form == ClaimForm::inclusion || form == ClaimForm::decrease ||
                   ((form == ClaimForm::boundary || form == ClaimForm::everywhere || form == ClaimForm::sampled) &&
                    (claim_family(id) == Family::thm5 || claim_family(id) == Family::thm5_decay));
  k.error_radius = iss ? ps.iss_M : k.condition.gamma;
  // The mirrored pair of `.sampled` gives both robots errors of the same norm: within both bounds.
  if (form == ClaimForm::sampled && !iss) k.error_radius = std::min(ps.gamma[0], ps.gamma[1]);
  if (form == ClaimForm::activation) {
    k.error_radius = activation_range_error(ps).total;
    k.speed_bound = largest_admissible_speed(ps);
    k.activation_range = ps.activation_range;
  }
  return k;
}

std::vector<int> distinct_robots(const ParameterSet& ps) {
  if (ps.w[0] == ps.w[1] && ps.gamma[0] == ps.gamma[1]) return {1};
  return {1, 2};
}

Claim make_claim(ClaimId id, const ParameterSet& ps, int robot, const ClaimOptions& options) {
  Claim c;
  c.id = id;
  c.robot = robot;
  c.parameter_set = ps.name;
  c.statement = statement_of(id);
  c.constants = claim_constants(id, ps, robot);
  c.options = options;
  c.variables = variables_of(id, ps, c.constants);
  switch (claim_form(id)) {
    case ClaimForm::boundary:
    case ClaimForm::everywhere:
      c.quantity_names = {"p_hat", "e", "p", "v"};
      c.domain_notes = {"v in U_ad (the box inputs.v_box) and |v_i| <= kb, by the coordinate intervals"};
      break;
    case ClaimForm::inclusion: c.quantity_names = {"p_hat", "e", "p"}; break;
    case ClaimForm::sampled:
      c.quantity_names = {"p_hat", "e", "p", "v"};
      c.domain_notes = {"v in U_ad (the box inputs.v_box) and |v| <= kb, by the coordinate intervals",
                        "tau in [0, Ts] (safety.Ts)"};
      break;
    case ClaimForm::activation:
      c.quantity_names = {"p", "u", "p_tau"};
      c.domain_notes = {"u = rate of the relative position: |u| <= |v_1| + |v_2| <= 2s whatever the headings",
                        "tau in [0, Ts] (safety.Ts)"};
      break;
    case ClaimForm::decrease:
      c.quantity_names = {"p_hat", "v1", "v2"};
      c.domain_notes = {"v1, v2 in U_ad (the box inputs.v_box) and |v_i| <= kb, by the coordinate intervals"};
      break;
    case ClaimForm::lipschitz_linear:
    case ClaimForm::lipschitz_squared: c.quantity_names = {"p", "q"}; break;
    case ClaimForm::markov:
      c.conclusion = "P(Gamma_1 > z) <= eta/2 (Markov's inequality, proof of Theorem 6)";
      return c;
  }
  // Names of the hypotheses and of the conclusion come from the templated function itself.
  std::vector<double> mid;
  for (const auto& v : c.variables) mid.push_back(0.5 * (v.lo + v.hi));
  const ClaimValues<double> vals = evaluate(c, mid);
  for (int i = 0; i < vals.num_hypotheses; ++i)
    c.hypotheses.push_back({vals.hypotheses[static_cast<std::size_t>(i)].name,
                            vals.hypotheses[static_cast<std::size_t>(i)].by_construction});
  c.conclusion = vals.conclusion.name;
  assert(static_cast<int>(c.quantity_names.size()) == vals.num_quantities);
  return c;
}

double largest_admissible_speed(const ParameterSet& ps) {
  // The box's farthest corner from 0 (U_ad ∩ {|v| <= kb} is convex: every norm up to min(kb, corner) is taken).
  const Vec2 far = ps.limits.v.lo.cwiseAbs().cwiseMax(ps.limits.v.hi.cwiseAbs());
  const double corner = std::sqrt(far.squaredNorm());
  // rounded up: the claim is then over a (slightly) larger set of inputs, never a smaller one
  return std::min(ps.kb, std::nextafter(corner, std::numeric_limits<double>::infinity()));
}

ActivationRangeError activation_range_error(const ParameterSet& ps) {
  ActivationRangeError out;
  switch (ps.range_noise.kind) {
    case NoiseModel::Kind::none:
      out.noise = 0.0;
      out.noise_text = "no range noise";
      break;
    case NoiseModel::Kind::uniform:
      out.noise = ps.range_noise.scale;
      out.noise_text = fmt::format("uniform range noise: half-width {:g} m", out.noise);
      break;
    case NoiseModel::Kind::gaussian:
      out.noise = 3.0 * ps.range_noise.scale;
      out.bounded = false;
      out.noise_text =
          fmt::format("Gaussian range noise has no bound: 3 sigma = {:g} m stands in (99.7 % of the draws)", out.noise);
      break;
  }
  // The tags' lever: min over tag pairs of d_nm <= d_n*m* <= |p| + |r_n*| + |r_m*| for the pair of shortest arms.
  auto shortest_arm = [](const TagMatrix& tags) {
    double s = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < tags.cols(); ++i) s = std::min(s, tags.col(i).norm());
    return s;
  };
  // Two tags per robot at r, -r and s, -s with |r| = |s|: a = s - r and b = s + r are orthogonal and, when
  // |p| >= |r|, one of p +- a, p +- b is no longer than p, so the smallest range is at most |p|; when
  // |p| < |r| it is below 3|r| <= 2R, below any activation range the claim can prove (docs/theory.md).
  const TagMatrix& t1 = ps.tags1;
  const TagMatrix& t2 = ps.tags2;
  const bool symmetric_pairs = t1.cols() == 2 && t2.cols() == 2 && t1.col(0) == -t1.col(1) && t2.col(0) == -t2.col(1) &&
                               t1.col(0).squaredNorm() == t2.col(0).squaredNorm() &&
                               3.0 * t1.col(0).norm() <= 2.0 * ps.R;
  if (symmetric_pairs) {
    out.lever = 0.0;
    out.lever_text = "two tags per robot symmetric about the centre with equal arms: the smallest range is at most |p|";
  } else {
    out.lever = shortest_arm(t1) + shortest_arm(t2);
    out.lever_text = fmt::format("the shortest tag arms on both robots: {:g} m", out.lever);
  }
  out.total = out.noise + out.lever;
  return out;
}

std::optional<InclusionOverDecay> thm5_inclusion_over_decay(const ParameterSet& ps) {
  if (!(ps.iss_Mdot < 0.0 && ps.iss_M > 0.0)) return std::nullopt;
  InclusionOverDecay d;
  d.lambda = -ps.iss_Mdot / ps.iss_M;
  const double slope = 2.0 * ps.gamma_h - 1.0;  // M(2γ_h − 1) ≥ 4R ⇔ the inclusion holds
  d.M_threshold = slope > 0.0 ? 4.0 * ps.R / slope : std::numeric_limits<double>::infinity();
  d.failure_time = ps.iss_M > d.M_threshold ? std::log(ps.iss_M / d.M_threshold) / d.lambda : 0.0;
  return d;
}

ClaimValues<double> evaluate(const Claim& claim, std::span<const double> x) {
  assert(static_cast<int>(x.size()) == claim_dimension(claim.id));
  return evaluate_claim<double>(claim.id, claim.constants, claim.options, x.data());
}

std::vector<std::pair<std::string, double>> named_values(const Claim& claim, std::span<const double> x) {
  std::vector<std::pair<std::string, double>> out;
  const ClaimValues<double> vals = evaluate(claim, x);
  for (int q = 0; q < vals.num_quantities; ++q) {
    const auto& name = claim.quantity_names[static_cast<std::size_t>(q)];
    out.emplace_back(name + ".x", vals.quantities[static_cast<std::size_t>(q)](0));
    out.emplace_back(name + ".y", vals.quantities[static_cast<std::size_t>(q)](1));
  }
  for (std::size_t i = 0; i < claim.variables.size(); ++i) {
    const bool named =
        std::any_of(out.begin(), out.end(), [&](const auto& kv) { return kv.first == claim.variables[i].name; });
    if (!named) out.emplace_back(claim.variables[i].name, x[i]);
  }
  return out;
}

}  // namespace relsafe::verify
