#include "relsafe/certify/attained_margin.hpp"

#include <fmt/format.h>

#include <array>
#include <chrono>

#include "relsafe/verify/claim_functions.hpp"
#include "relsafe/verify/exact_rational.hpp"

#include "exact_polynomial.hpp"

namespace relsafe::certify {

namespace {

using namespace exact_polynomial;  // Poly, Q, the symbol rules, text

int degree(const Exponents& e) {
  int d = 0;
  for (auto k : e) d += k;
  return d;
}

/// A refusal: the method does not fit the claim (never a verdict on it).
struct Refusal {
  std::string why;
};

Poly var(int i) { return Poly::variable(i); }
Poly sq(const Vec2T<Poly>& a) { return a(0) * a(0) + a(1) * a(1); }

/// The symmetric matrix of f's quadratic part: diagonal d[j] and off-diagonal o[j][k] (coefficient of
/// x_j x_k halved); refuses terms of degree 1 or above 2 when `pure`.
struct Quadratic {
  std::array<Q, kVars> d{};
  std::array<std::array<Q, kVars>, kVars> o{};
};
Quadratic quadratic_part(const Poly& f, bool pure) {
  Quadratic q;
  for (const auto& [e, c] : f.terms()) {
    const int deg = degree(e);
    if (deg == 0) continue;
    if (deg != 2) {
      if (pure) throw Refusal{"the remainder has terms of degree other than 0 and 2"};
      continue;
    }
    int j = -1, k = -1;
    for (int i = 0; i < kVars; ++i) {
      if (e[static_cast<std::size_t>(i)] == 2) j = k = i;
      if (e[static_cast<std::size_t>(i)] == 1) (j < 0 ? j : k) = i;
    }
    if (j == k) q.d[static_cast<std::size_t>(j)] = c;
    else
      q.o[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)] =
          q.o[static_cast<std::size_t>(k)][static_cast<std::size_t>(j)] = c / 2;
  }
  return q;
}
/// Gershgorin's radius of row j: Σ_{k≠j} |o[j][k]|.
Q row_radius(const Quadratic& q, int j) {
  Q r = 0;
  for (int k = 0; k < kVars; ++k)
    if (k != j) {
      const Q& x = q.o[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)];
      r += x < 0 ? Q(-x) : x;
    }
  return r;
}

/// A hypothesis Σ c_j x_j² − ρ² ≤ 0 (c_j > 0, no cross terms): a "diagonal ball" in its variables.
struct Ball {
  std::string name;
  Poly slack;
  std::array<Q, kVars> weight{};  ///< c_j (0 for the variables it does not involve)
  int hypothesis = -1;            ///< the claim's hypothesis it is (−1: none)
};
std::optional<Ball> as_ball(const std::string& name, const Poly& slack, int hypothesis = -1) {
  Ball b{name, slack, {}, hypothesis};
  for (const auto& [e, c] : slack.terms()) {
    if (degree(e) == 0) continue;
    int j = -1;
    for (int i = 0; i < kVars; ++i)
      if (e[static_cast<std::size_t>(i)] == 2) j = i;
    if (degree(e) != 2 || j < 0 || c <= 0) return std::nullopt;
    b.weight[static_cast<std::size_t>(j)] = c;
  }
  return b;
}

/// f ≤ c wherever every ball's slack ≤ 0: f − Σ λ_i slack_i = xᵀAx + c identically, with λ_i ≥ 0 chosen
/// by Gershgorin's rule and A diagonally dominant with a non-positive diagonal, hence negative
/// semidefinite (xᵀAx ≤ Σ_j x_j²(A_jj + Σ_{k≠j}|A_jk|) ≤ 0). Returns c and the steps; refuses otherwise.
Q quadratic_bound(const Poly& f, const std::vector<Ball>& balls, std::vector<std::string>& steps,
                  std::vector<AttainedMarginCertificate::Multiplier>& used_multipliers) {
  const Quadratic qf = quadratic_part(f, false);
  Poly r = f;
  std::array<bool, kVars> used{};
  std::string lambdas;
  for (const Ball& b : balls) {
    bool disjoint = true;
    for (int j = 0; j < kVars; ++j)
      if (b.weight[static_cast<std::size_t>(j)] > 0 && used[static_cast<std::size_t>(j)]) disjoint = false;
    if (!disjoint) continue;  // dropping a hypothesis only enlarges the set the bound holds on
    Q lambda = 0;
    for (int j = 0; j < kVars; ++j) {
      const Q& w = b.weight[static_cast<std::size_t>(j)];
      if (w <= 0) continue;
      used[static_cast<std::size_t>(j)] = true;
      const Q need = (qf.d[static_cast<std::size_t>(j)] + row_radius(qf, j)) / w;
      if (need > lambda) lambda = need;
    }
    if (lambda == 0) continue;
    r -= Poly(lambda) * b.slack;
    lambdas += fmt::format("{}{} x [{}]", lambdas.empty() ? "" : " + ", text(lambda), b.name);
    used_multipliers.push_back({b.hypothesis, b.name, text(lambda)});
  }
  const Quadratic qr = quadratic_part(r, true);
  for (int j = 0; j < kVars; ++j) {
    const Q& djj = qr.d[static_cast<std::size_t>(j)];
    if (djj > 0 || Q(-djj) < row_radius(qr, j))
      throw Refusal{
          fmt::format("the remainder's quadratic form is not diagonally dominant with a non-positive diagonal "
                      "(coordinate {})",
                      j)};
  }
  steps.push_back(
      fmt::format("identically f = {}{}x^T A x + {}, A diagonally dominant with a non-positive diagonal "
                  "(negative semidefinite)",
                  lambdas, lambdas.empty() ? "" : " + ", text(r.constant())));
  return r.constant();
}

/// lipschitz.linear, coordinates [p, q], the symbol d = ‖p − q‖ (coordinate 4).
AttainedMarginCertificate difference_quotient(const verify::Claim& claim) {
  AttainedMarginCertificate out;
  out.method = "difference quotient";
  const verify::ClaimConstants<Poly> k = claim.constants.cast<Poly>();
  std::array<Poly, kVars> x;
  for (int i = 0; i < kVars; ++i) x[static_cast<std::size_t>(i)] = var(i);
  const Vec2T<Poly> p(x[0], x[1]), q(x[2], x[3]);
  const Poly dh = barrier_h(p, k.condition.R) - barrier_h(q, k.condition.R);
  const Vec2T<Poly> mid((x[0] + x[2]) / Poly(2), (x[1] + x[3]) / Poly(2));
  const Vec2T<Poly> g = J_barrier_h_p(mid);
  const Vec2T<Poly> pq = p - q;
  if (!(dh == pq(0) * g(0) + pq(1) * g(1)))
    throw Refusal{"h(p) - h(q) is not (p - q)^T grad h((p + q)/2) identically (h is not quadratic)"};
  out.steps.push_back(
      "h(p) - h(q) = (p - q)^T g identically, g = grad h((p + q)/2) = p + q (the core's h and its gradient)");
  // The claim's own conclusion, on both branches of |h(p) - h(q)|: lhs = +-(h(p) - h(q)), rhs = gamma_h d.
  std::vector<Ball> balls;
  for (const int sign : {1, -1}) {
    SymbolRules rules;
    rules.roots.emplace_back(sq(pq), x[4]);
    rules.nonnegative.push_back(Poly(sign) * dh);
    const RulesScope scope(rules);
    const verify::ClaimValues<Poly> v = verify::evaluate_claim<Poly>(claim.id, k, claim.options, x.data());
    if (!(v.conclusion.lhs == Poly(sign) * dh) || !(v.conclusion.rhs == k.condition.gamma_h * x[4]))
      throw Refusal{"the claim's conclusion is not |h(p) - h(q)| <= gamma_h |p - q|"};
    if (sign == 1)
      for (int i = 0; i < v.num_hypotheses; ++i) {
        const auto& h = v.hypotheses[static_cast<std::size_t>(i)];
        if (h.by_construction) continue;
        if (auto b = as_ball(h.name, h.lhs - h.rhs, i)) balls.push_back(*b);
      }
  }
  const Q gamma_h = verify::exact_rational(claim.constants.condition.gamma_h);
  if (gamma_h < 0) throw Refusal{"gamma_h < 0"};
  out.steps.push_back(
      "|h(p) - h(q)| <= |p - q| |g| (Cauchy-Schwarz), so the claim holds where |g|^2 <= gamma_h^2 (gamma_h >= 0)");
  const Poly f = sq(g) - Poly(gamma_h * gamma_h);
  const Q c = quadratic_bound(f, balls, out.steps, out.multipliers);
  out.constant = text(c);
  out.steps.back().replace(out.steps.back().find("f ="), 3, "|g|^2 - gamma_h^2 =");
  if (c > 0) throw Refusal{fmt::format("|g|^2 - gamma_h^2 is bounded only by {} > 0 on D x D", text(c))};
  out.steps.push_back(fmt::format(
      "so |g|^2 - gamma_h^2 <= {} (<= 0) on D x D: |h(p) - h(q)| <= gamma_h |p - q|, with equality at p = q", text(c)));
  out.applies = true;
  return out;
}

/// An everywhere claim, coordinates [p̂, e, v]; the symbol n = ‖p̂‖ (coordinate 6).
AttainedMarginCertificate shrunk_norm(const verify::Claim& claim) {
  AttainedMarginCertificate out;
  out.method = "shrunk norm";
  const verify::ClaimConstants<Poly> k = claim.constants.cast<Poly>();
  const Family family = verify::claim_family(claim.id);
  std::array<Poly, kVars> x;
  for (int i = 0; i < kVars; ++i) x[static_cast<std::size_t>(i)] = var(i);
  const Vec2T<Poly> p_hat(x[0], x[1]), e(x[2], x[3]);
  const Poly& n = x[6];
  const Poly radicand = sq(p_hat);
  const Q r = verify::exact_rational(claim.constants.error_radius);
  const Q kb = verify::exact_rational(claim.constants.speed_bound);
  if (r <= 0 || kb < 0) throw Refusal{"needs an error radius > 0 and a speed bound >= 0"};
  out.steps.push_back(fmt::format(
      "for v with a_F^T v <= b_F and |v| <= kb = {}: a_c^T v = a_F^T v + (a_c - a_F)^T v <= b_F + |e| kb <= b_F + r kb "
      "(r = {}, Cauchy-Schwarz), where a_c - a_F = e identically; so violation <= G = b_F + r kb - b_c",
      text(kb), text(r)));
  // Each branch of the condition's max is a case: {d >= 0} and {d <= 0} for its difference d.
  std::vector<std::vector<Poly>> pending{{}};
  std::vector<std::string> labels{""};  // which argument each branch's max takes
  while (!pending.empty()) {
    std::vector<Poly> signs = pending.back();
    pending.pop_back();
    const std::string label = labels.back();
    labels.pop_back();
    SymbolRules rules;
    rules.roots.emplace_back(radicand, n);
    rules.nonnegative = signs;
    Poly G;
    try {
      const RulesScope scope(rules);
      const verify::ClaimInInput<Poly> in = verify::everywhere_claim_in_input(family, k, x.data());
      const Vec2T<Poly> da = in.conclusion.a - in.admitted.a;
      if (!(da(0) == e(0)) || !(da(1) == e(1))) throw Refusal{"a_conclusion - a_condition is not e identically"};
      G = (in.admitted.b + Poly(r * kb) - in.conclusion.b).reduced(6, radicand);
    } catch (const UndecidedMax& u) {
      if (signs.size() >= 2) throw Refusal{"more than two nested branches"};
      for (const int s : {1, -1}) {
        std::vector<Poly> more = signs;
        more.push_back(Poly(s) * u.difference);
        pending.push_back(more);
        labels.push_back(label + (s > 0 ? "max(a, b) = a, a >= b" : "max(a, b) = b, a <= b") +
                         (signs.empty() ? "" : " within "));
      }
      continue;
    }
    const std::string where = signs.empty() ? "everywhere" : "on the branch " + label;
    // (a) a negative semidefinite quadratic in (p_hat, e), bounded using |e|^2 <= r^2
    bool has_n = false;
    for (const auto& [ex, c] : G.terms())
      if (ex[6] > 0) has_n = true;
    if (!has_n) {
      std::vector<std::string> sub;
      std::vector<AttainedMarginCertificate::Multiplier> used;
      try {
        const Q c = quadratic_bound(G, {*as_ball("|e|^2 <= r^2", sq(e) - Poly(r * r))}, sub, used);
        if (c <= 0) {
          out.steps.push_back(fmt::format("{}: {} <= 0", where, sub.back().replace(sub.back().find("f ="), 3, "G =")));
          out.cases.push_back({where, "quadratic", used.empty() ? "0" : used.front().lambda, text(c), ""});
          continue;
        }
      } catch (const Refusal&) {
      }
    }
    // (b) the reverse triangle inequality |p_hat + e| >= |p_hat| - r, on the branch n - r >= 0
    if (signs.size() == 1 && signs[0] == n - Poly(r)) {
      Exponents exx{};
      exx[2] = 2;
      const Q W = -G.coefficient(exx);
      const Vec2T<Poly> ne_rp(n * e(0) + Poly(r) * p_hat(0), n * e(1) + Poly(r) * p_hat(1));
      const Poly S = Poly(W) * (-sq(ne_rp) + n * (n - Poly(r)) * (sq(e) - Poly(r * r)));
      if (W >= 0 && (Poly(r) * n * G - S).reduced(6, radicand).is_zero()) {
        out.steps.push_back(fmt::format(
            "{} (n = |p_hat| >= r > 0): r n G = W (-|n e + r p_hat|^2 + n (n - r)(|e|^2 - r^2)) modulo n^2 = |p_hat|^2, "
            "W = {} >= 0, each factor of known sign, so G <= 0",
            where, text(W)));
        out.cases.push_back({where, "reverse-triangle", "", "", text(W)});
        continue;
      }
    }
    throw Refusal{fmt::format("G <= 0 not established {}", where)};
  }
  out.steps.push_back("so violation <= G <= 0 wherever the hypotheses hold (v relaxed from U_ad to the kb ball)");
  out.applies = true;
  return out;
}

}  // namespace

AttainedMarginCertificate attained_margin_certificate(const verify::Claim& claim) {
  auto refused = [](const std::string& why) {
    AttainedMarginCertificate out;
    out.refusal = "refused: " + why;
    return out;
  };
  try {
    switch (verify::claim_form(claim.id)) {
      case verify::ClaimForm::lipschitz_linear: return difference_quotient(claim);
      case verify::ClaimForm::everywhere: return shrunk_norm(claim);
      default: break;
    }
    return refused("no attained-margin method for this claim's form");
  } catch (const Refusal& r) {
    return refused(r.why);
  } catch (const exact_polynomial::NotPolynomial&) {
    return refused("the claim's formula is not polynomial in its coordinates and symbols");
  }
}

ProverResult prove_attained_margin(const verify::Claim& claim) {
  const auto t0 = std::chrono::steady_clock::now();
  const AttainedMarginCertificate cert = attained_margin_certificate(claim);
  return exact_polynomial::exact_proof_result(cert.applies ? std::optional<double>(0.0) : std::nullopt, cert.refusal,
                                              t0);
}

}  // namespace relsafe::certify
