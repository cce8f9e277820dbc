#include "relsafe/certify/certificate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <limits>
#include <memory>
#include <numbers>
#include <span>
#include <string>
#include <thread>
#include <utility>

#include "relsafe/certify/assumptions.hpp"
#include "relsafe/certify/attained_margin.hpp"
#include "relsafe/certify/claim_symmetry.hpp"
#include "relsafe/certify/exact_multipliers.hpp"
#include "relsafe/certify/lagrangian.hpp"
#include "relsafe/certify/proof_export.hpp"
#include "relsafe/core/safety_qp.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/parameter_schema.hpp"
#include "relsafe/verify/exact.hpp"
#include "relsafe/verify/falsifier.hpp"
#include "relsafe/version.hpp"

namespace relsafe::certify {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr const char* kKbBall = "assumption.kb_ball";
constexpr const char* kWeights = "assumption.weights";
const std::string kFeasiblePrefix = "qp.feasible.";
const std::string kJointPrefix = "qp.joint.";

std::string feasible_id(Family f) { return kFeasiblePrefix + std::string(family_name(f)); }

struct Task {
  std::string id;
  int robot = 1;
  std::optional<double> share;  ///< --shares: the robot's share w replaced by this one
};

/// Claims whose constants contain the robot's share w: the families' boundary, everywhere and Markov
/// claims, qp.feasible.* and qp.joint.* (not the Lipschitz bounds, (4.11)'s inclusion or the assumptions).
bool depends_on_share(const std::string& id) {
  if (id.rfind(kFeasiblePrefix, 0) == 0 || id.rfind(kJointPrefix, 0) == 0) return true;
  const auto claim = verify::claim_from_name(id);
  if (!claim) return false;
  const verify::ClaimForm form = verify::claim_form(*claim);
  return form == verify::ClaimForm::boundary || form == verify::ClaimForm::everywhere ||
         form == verify::ClaimForm::markov || form == verify::ClaimForm::sampled;
}

/// A proof record of `kind` for `claim`, with the claim's statement and the parameter set's U_ad and T_s.
std::shared_ptr<ClaimProof> claim_proof(std::string kind, const verify::Claim& claim, const ParameterSet& ps) {
  auto proof = std::make_shared<ClaimProof>();
  proof->kind = std::move(kind);
  proof->id = claim.id;
  proof->constants = claim.constants;
  proof->options = claim.options;
  proof->v_box = ps.limits.v;
  proof->Ts = ps.Ts;
  return proof;
}

/// The proof record of `<family>.sampled` by its share lemmas, in the view `ps`: with the other robot's condition
/// constants (its w and γ there), which its lemma must carry — the file records them for the checker.
std::shared_ptr<ClaimProof> share_lemmas_proof(const verify::Claim& claim, const ParameterSet& ps) {
  auto proof = claim_proof("share-lemmas", claim, ps);
  proof->other_robot = ps.condition_params(2 - claim.robot);  // robot 1 -> index 1, robot 2 -> index 0
  return proof;
}

/// The parameter set as robot `robot` of a pair with shares (w, 1 − w) sees it.
ParameterSet with_share(const ParameterSet& ps, int robot, double w) {
  ParameterSet out = ps;
  const std::size_t own = static_cast<std::size_t>(robot - 1), other = 1 - own;
  out.w[own] = w;
  out.w[other] = 1.0 - w;
  out.w_text[own] = fmt::format("{}", out.w[own]);
  out.w_text[other] = fmt::format("{}", out.w[other]);
  return out;
}

void take_witness(CertificateEntry& e, const verify::ExactEvaluation& ev) {
  e.witness = ev.quantities;
  e.witness_decimal = ev.quantities_decimal;
  e.exact = ev;
}

/// A pointwise claim: witness search first (verify's falsifier, exact re-check), then the prover —
/// aiming at half the margin the search saw (a certified margin), then at the claim itself.
CertificateEntry decide_pointwise(verify::ClaimId id, const ParameterSet& ps, int robot, const CertifyOptions& opt,
                                  double seconds) {
  const auto t0 = Clock::now();
  CertificateEntry e;
  const verify::Claim claim = verify::make_claim(id, ps, robot);
  e.statement = claim.statement;
  verify::FalsifierOptions fo;
  fo.budget = opt.falsifier_budget;
  fo.seed = verify::claim_seed(opt.seed, id, robot);
  fo.threads = 1;
  fo.deadline = verify::Deadline::after(seconds);  // the claim's share of the wall-clock budget, a safety net
  const verify::ClaimResult found = verify::falsify(claim, fo);
  const std::string search_note = found.stopped_by == verify::kStoppedByTime
                                      ? "the time budget stopped the witness search before its evaluation budget"
                                      : "";
  e.seed = fo.seed;
  e.evaluations = found.evaluations;
  if (found.verdict == verify::Verdict::falsified && found.exact) {
    e.status = ProofStatus::falsified;
    e.method = fmt::format("witness search ({}), checked in exact arithmetic", found.found_by);
    e.margin = -found.max_violation.value_or(0.0);
    take_witness(e, *found.exact);
    e.note = found.note;
    e.seconds = since(t0);
    return e;
  }
  auto add_note = [&e](const std::string& n) {
    if (!n.empty()) e.note += (e.note.empty() ? "" : "; ") + n;
  };
  if (found.max_violation) e.margin_observed = -*found.max_violation;

  if (id == verify::ClaimId::thm6_markov) {
    // Not a pointwise claim: the thesis proves it with Markov's inequality; report the numbers.
    e.method = "analytic: Markov's inequality, as in the proof of Theorem 6 (5.11)-(5.17); not the interval prover";
    if (found.markov) {
      const auto& m = *found.markov;
      e.status = ProofStatus::proved;
      // the margin bounded rigorously (the threshold r* bracketed, the tail evaluated exactly: markov_margin.hpp)
      const std::optional<MarkovMargin> bound = markov_margin(claim.constants.condition);
      e.margin = bound ? bound->margin : m.eta_half - m.worst_case.sup;
      if (bound && opt.record_proofs) {
        auto proof = claim_proof("markov", claim, ps);
        proof->markov = bound;
        e.proof = proof;
      }
      e.note = fmt::format(
          "Gamma1 >= 0 and z* = (2/eta) E Gamma1 = {:.6g} > 0, so P(Gamma1 > z*) <= E Gamma1 / z* = eta/2 = {:.6g} for every "
          "error law with E|e| = {:.6g}, E|e|^2 = {:.6g}; the worst such law gives {:.6g} ({}), a Gaussian {:.3g} (+/- {:.1g})",
          m.z, m.eta_half, m.m1, m.m2, m.worst_case.sup, m.worst_case.regime, m.gaussian.value, m.gaussian.error_bound);
    } else {
      e.note = "the Markov step could not be evaluated";
    }
    e.coverage = e.status == ProofStatus::proved ? 1.0 : 0.0;
    e.seconds = since(t0);
    return e;
  }

  if (verify::claim_form(id) == verify::ClaimForm::decrease) {
    // True with no margin for thm5_decay (its condition is built so): the exact multipliers first.
    const ExactMultiplierCertificate mc = exact_multiplier_certificate(claim);
    const ProverResult exact = prove_by_exact_multipliers(claim);
    if (exact.status == ProofStatus::proved) {
      std::string lambdas;
      for (const auto& [name, lambda] : mc.multipliers)
        lambdas += fmt::format("{}{} x [{}]", lambdas.empty() ? "" : " + ", lambda, name);
      e.status = ProofStatus::proved;
      e.method = fmt::format(
          "exact multipliers: the claim's formula over exact polynomials (GMP rationals); violation = {} + r(p_hat) "
          "identically, r = A|p_hat|^2 + B <= {} on D",
          lambdas, mc.remainder_max);
      e.margin = exact.certified_margin;
      e.coverage = 1.0;
      e.stopped_by = exact.stopped_by;
      if (opt.record_proofs) {
        auto proof = claim_proof("exact-multipliers", claim, ps);
        proof->multipliers = mc;
        e.proof = proof;
      }
      add_note(search_note);
      e.seconds = since(t0);
      return e;
    }
    add_note(fmt::format("exact multipliers {}", exact.stopped_by));
  }

  if (verify::claim_form(id) == verify::ClaimForm::lipschitz_linear ||
      verify::claim_form(id) == verify::ClaimForm::everywhere) {
    // True with the margin attained (lipschitz.linear at p = q, prop1.everywhere on a curve of tight
    // positions): the exact attained-margin proof first; branch and bound cannot close such claims.
    const AttainedMarginCertificate ac = attained_margin_certificate(claim);
    if (ac.applies) {
      std::string steps;
      for (const std::string& s : ac.steps) steps += (steps.empty() ? "" : "; ") + s;
      e.status = ProofStatus::proved;
      e.method = fmt::format("attained margin ({}): the claim's formula over exact polynomials (GMP rationals); {}",
                             ac.method, steps);
      e.margin = 0.0;
      e.coverage = 1.0;
      e.stopped_by = "complete";
      add_note("the margin is attained: no positive margin can be certified");
      add_note(search_note);
      if (opt.record_proofs) {
        auto proof = claim_proof("attained-margin", claim, ps);
        proof->attained = ac;
        e.proof = proof;
      }
      e.seconds = since(t0);
      return e;
    }
    if (verify::claim_form(id) == verify::ClaimForm::lipschitz_linear)
      add_note(fmt::format("attained margin {}", ac.refusal));
  }

  ProverOptions po;
  auto remaining = [&] { return std::max(1e-3, seconds - since(t0)); };
  ProverResult result;
  bool have = false;
  std::string how = "interval branch and bound (CGAL Interval_nt, natural and mean-value forms)";
  // 1. With v eliminated by duality (family claims): fewer coordinates, proves or gives up.
  //    First aim at half the margin the witness search saw (a certified margin) — with
  //    CertifyOptions::fall_back_to_zero_margin going on in the same tree at margin 0 where that margin is
  //    not met within the budget — then at the claim from scratch.
  // 2. The branch and bound over every coordinate, which can also find a box of counterexamples.
  // A claim on the invariance list (claim_symmetry.hpp) is decided over a fundamental region of a symmetry
  // group: first the ray p̂ = (r, 0) with v relaxed to the k_b ball (every orthogonal map; 3 position
  // coordinates), then the wedge or the quadrant of the largest group of the square's symmetries that maps
  // U_ad onto itself (the claim takes the same values at every image of a point).
  struct Pass {
    bool by_duality;
    double margin;
    ClaimSymmetry symmetry;
  };
  std::vector<Pass> passes;
  const bool observed = e.margin_observed && *e.margin_observed > 1e-9;
  const ClaimSymmetry group =
      claim_symmetry(id, ps.limits.v.lo(0), ps.limits.v.hi(0), ps.limits.v.lo(1), ps.limits.v.hi(1));
  if (is_linear_in_input(id)) {
    for (ClaimSymmetry sym : {ClaimSymmetry::rotations, group}) {
      // (the relaxation is sound for any U_ad; it is used, like the groups, only where U_ad is symmetric)
      if (sym == ClaimSymmetry::rotations && (group == ClaimSymmetry::none || !opt.ball_relaxation)) continue;
      if (observed) passes.push_back({true, 0.5 * *e.margin_observed, sym});
      passes.push_back({true, 0.0, sym});
    }
  } else if (observed) {
    passes.push_back({false, 0.5 * *e.margin_observed, group});
  }
  // (the wedge of `square` is a hypothesis of the duality prover's claim; the full branch and bound, over the
  // claim's own function, keeps the quadrant)
  passes.push_back({false, 0.0, group == ClaimSymmetry::square ? ClaimSymmetry::axes : group});
  // The claim over the pass's region: p̂ (and for rotations e_y) reduced, v over [−k_b, k_b]² when relaxed.
  auto reduced_claim = [&claim](ClaimSymmetry sym) {
    verify::Claim r = claim;
    if (sym == ClaimSymmetry::none) return r;
    std::array<double, 4> lo{}, hi{};
    for (std::size_t i = 0; i < 4; ++i) lo[i] = r.variables[i].lo, hi[i] = r.variables[i].hi;
    reduce_domain<double>(sym, lo, hi);
    for (std::size_t i = 0; i < 4; ++i) r.variables[i].lo = lo[i], r.variables[i].hi = hi[i];
    if (relaxes_input_box(sym))
      for (std::size_t i = r.variables.size() - 2; i < r.variables.size(); ++i)
        r.variables[i].lo = -r.constants.speed_bound, r.variables[i].hi = r.constants.speed_bound;
    return r;
  };
  ClaimSymmetry used = ClaimSymmetry::none;
  std::shared_ptr<ClaimProof> proof;
  for (std::size_t k = 0; k < passes.size() && !have; ++k) {
    const Pass& pass = passes[k];
    po.required_margin = pass.margin;
    po.fall_back_to_zero_margin =
        opt.fall_back_to_zero_margin && pass.by_duality;  // the full branch and bound keeps its two
    po.max_boxes = opt.max_boxes;                         // per pass (and per margin, after a fall-back to margin 0)
    po.max_seconds = remaining();                         // the claim's share of the wall-clock budget, a safety net
    if (opt.record_proofs) {
      proof = claim_proof(pass.by_duality ? "duality" : "box", claim, ps);
      proof->required_margin = po.required_margin;
      proof->symmetry = pass.symmetry;
      po.record = &proof->record;
    }
    const verify::Claim reduced = reduced_claim(pass.symmetry);
    result = pass.by_duality ? prove_by_duality(reduced, po, pass.symmetry) : prove(reduced, po);
    e.boxes += result.boxes;
    used = pass.symmetry;
    have = result.status == ProofStatus::proved || result.status == ProofStatus::falsified;
    if (result.status == ProofStatus::proved) {
      if (proof) proof->required_margin = result.required_margin;
      if (result.required_margin > 0)
        result.certified_margin = std::max(result.required_margin, result.certified_margin.value_or(0.0));
      if (pass.by_duality)
        how =
            "interval branch and bound over the position coordinates with v eliminated by duality (lambda per box; CGAL "
            "Interval_nt, natural and mean-value forms)";
    }
  }
  if (used != ClaimSymmetry::none) how = fmt::format("{}; {}", symmetry_method_text(used), how);
  e.status = result.status;
  e.coverage = result.coverage;
  e.stopped_by = result.stopped_by;
  if (result.status == ProofStatus::proved) {
    e.method = fmt::format("{}, {} boxes", how, e.boxes);
    e.margin = result.certified_margin;
    e.proof = proof;
    if (!e.margin) e.note = "no point of the domain satisfies the hypotheses: the claim holds vacuously";
  } else if (result.status == ProofStatus::falsified) {
    e.method = "interval branch and bound found a box of counterexamples; its midpoint checked in exact arithmetic";
    if (result.exact) {
      take_witness(e, *result.exact);
      e.margin = -result.exact->violation;
    }
  } else {
    e.method = "interval branch and bound (budget exhausted) and witness search (no violation found)";
    add_note(fmt::format("stopped by the {}; {:.4f}% of the {} decided", result.stopped_by, 100.0 * result.coverage,
                         used == ClaimSymmetry::none ? "domain" : "domain reduced by symmetry"));
  }
  add_note(search_note);
  if (found.tightest_gamma_h)
    e.note += (e.note.empty() ? "" : "; ") +
              fmt::format("tightest gamma_h of this form found: >= {:.6g}{}", found.tightest_gamma_h->tightest,
                          found.tightest_gamma_h->grows_without_bound ? " (grows without bound)" : "");
  e.seconds = since(t0);
  return e;
}

/// `<family>.everywhere` of a family.
verify::ClaimId everywhere_claim_of(Family f) {
  for (verify::ClaimId id : verify::all_claim_ids())
    if (verify::claim_form(id) == verify::ClaimForm::everywhere && verify::claim_family(id) == f) return id;
  return verify::ClaimId::cor1_everywhere;
}

/// The share lemma of `<family>.sampled` for every robot whose constants differ, at hold time T: the
/// family's everywhere claim with the truth in C and the conclusion 2T pᵀv ≤ w h(p) (claim_functions.hpp,
/// sampled_share_halfplane). Both robots' lemmas give h(p(τ)) ≥ 0 for τ ∈ [0, T], whatever their headings
/// and errors (docs/theory.md, "Safety between samples"). Proved by duality, or not at all. `timed_out` is set
/// when the wall-clock safety net stopped a pass (its result then depends on the machine's speed).
/// With `proofs`, each robot's proof is recorded (ProverOptions::record) and kept there when all are proved.
bool share_lemmas_hold(Family f, const ParameterSet& ps, double hold, long max_boxes, double seconds, long& boxes,
                       bool& timed_out, std::vector<std::shared_ptr<const CertificateEntry>>* proofs = nullptr) {
  std::vector<std::shared_ptr<const CertificateEntry>> kept;
  for (int robot : verify::distinct_robots(ps)) {
    verify::Claim lemma = verify::make_claim(everywhere_claim_of(f), ps, robot, {.truth_in_safe_set = true});
    lemma.constants.share_hold_time = hold;
    ProverOptions po;
    po.max_boxes = max_boxes;
    po.max_seconds = std::max(1e-3, seconds);
    std::shared_ptr<ClaimProof> proof;
    if (proofs) {
      proof = claim_proof("duality", lemma, ps);
      po.record = &proof->record;
    }
    const ProverResult r = prove_by_duality(lemma, po);
    boxes += r.boxes;
    if (r.stopped_by == verify::kStoppedByTime) timed_out = true;
    if (r.status != ProofStatus::proved) return false;
    if (proof) {
      proof->required_margin = r.required_margin;
      auto entry = std::make_shared<CertificateEntry>();
      entry->id = verify::claim_name(lemma.id);
      entry->robot = robot;
      entry->method =
          fmt::format("share lemma at T = {:g} s: interval branch and bound with v eliminated by duality", hold);
      entry->margin = r.certified_margin;
      entry->proof = proof;
      kept.push_back(std::move(entry));
    }
  }
  if (proofs) *proofs = std::move(kept);
  return true;
}

/// `<family>.sampled`: the witness search over the mirrored pair (a witness is a configuration and a τ at
/// which the true distance drops below 2R, checked exactly); the proof by the share lemmas at the set's T_s;
/// then how long the inputs may be held: the closed form 1/(2α) and a bisection of the share lemmas.
CertificateEntry decide_sampled(verify::ClaimId id, const ParameterSet& ps, int robot, const CertifyOptions& opt,
                                double seconds) {
  const auto t0 = Clock::now();
  auto remaining = [&] { return std::max(1e-3, seconds - since(t0)); };
  CertificateEntry e;
  const verify::Claim claim = verify::make_claim(id, ps, robot);
  const Family f = verify::claim_family(id);
  e.statement = claim.statement;
  verify::FalsifierOptions fo;
  fo.budget = opt.falsifier_budget;
  fo.seed = verify::claim_seed(opt.seed, id, robot);
  fo.threads = 1;
  fo.deadline = verify::Deadline::after(0.5 * seconds);
  const verify::ClaimResult found = verify::falsify(claim, fo);
  e.seed = fo.seed;
  e.evaluations = found.evaluations;
  const bool falsified = found.verdict == verify::Verdict::falsified && found.exact;
  if (found.max_violation) e.margin_observed = -*found.max_violation;
  bool timed_out = false;  // the wall-clock safety net stopped a share-lemma pass
  // The hold time: the closed form and a bisection with a small budget per step (kSteps halvings).
  constexpr int kSteps = 5;
  const long step_boxes = std::min<long>(opt.max_boxes, 100'000);
  HoldTime ht;
  ht.Ts = ps.Ts;
  ht.closed_form = 1.0 / (2.0 * ps.alpha);
  // The share lemmas' proofs at the closed form and at Ts (proof files: docs/certify.md), when recorded.
  std::vector<std::shared_ptr<const CertificateEntry>> closed_form_lemmas, ts_lemmas;
  auto* const closed_form_record = opt.record_proofs ? &closed_form_lemmas : nullptr;
  ht.closed_form_confirmed =
      share_lemmas_hold(f, ps, ht.closed_form, step_boxes, remaining(), e.boxes, timed_out, closed_form_record);
  std::string closed_form_how = "by the share lemmas' branch and bound";
  if (!ht.closed_form_confirmed) {
    // At T = 1/(2α) the share lemma is the everywhere form with the truth in C, divided by α: 2T pᵀv − w h(p) =
    // (pᵀv − wα h(p))/α identically. So an attained-margin proof of `<family>.everywhere` confirms it too.
    bool all = true;
    closed_form_lemmas.clear();
    for (int r : verify::distinct_robots(ps)) {
      const verify::Claim everywhere = verify::make_claim(everywhere_claim_of(f), ps, r);
      const AttainedMarginCertificate ac = attained_margin_certificate(everywhere);
      all = all && ac.applies;
      if (all && opt.record_proofs) {
        auto proof = claim_proof("attained-margin", everywhere, ps);
        proof->attained = ac;
        auto entry = std::make_shared<CertificateEntry>();
        entry->id = verify::claim_name(everywhere.id);
        entry->robot = r;
        entry->method = fmt::format("attained margin ({}): the share lemma at 1/(2 alpha) divided by alpha", ac.method);
        entry->margin = 0.0;
        entry->proof = proof;
        closed_form_lemmas.push_back(std::move(entry));
      }
    }
    ht.closed_form_confirmed = all;
    closed_form_how =
        "by the attained-margin proof of the everywhere form (the share lemma at 1/(2 alpha) is it divided by alpha)";
  }
  // The share lemma is monotone in T (for pᵀv > 0 a smaller T only helps; for pᵀv ≤ 0 it holds as h(p) ≥ 0):
  // proved at the closed form, it is proved at every T_s ≤ 1/(2α).
  const bool by_closed_form = !falsified && ht.closed_form_confirmed && ht.closed_form >= ps.Ts;
  const bool proved_at_Ts =
      by_closed_form || (!falsified && share_lemmas_hold(f, ps, ps.Ts, step_boxes, remaining(), e.boxes, timed_out,
                                                         opt.record_proofs ? &ts_lemmas : nullptr));
  double lo = proved_at_Ts ? ps.Ts : 0.0;
  double hi = falsified || !proved_at_Ts ? ps.Ts : 2.0 * std::max(ps.Ts, ht.closed_form);
  if (ht.closed_form_confirmed && ht.closed_form > lo && ht.closed_form < hi) lo = ht.closed_form;
  if (!ht.closed_form_confirmed && ht.closed_form > lo && ht.closed_form < hi) hi = ht.closed_form;
  for (; ht.bisection_steps < kSteps && hi > lo; ++ht.bisection_steps) {
    const double mid = 0.5 * (lo + hi);
    (share_lemmas_hold(f, ps, mid, step_boxes, remaining(), e.boxes, timed_out) ? lo : hi) = mid;
  }
  ht.largest_proved = lo;
  ht.smallest_unproved = hi;
  e.hold_time = ht;
  const std::string reach = fmt::format(
      "held inputs: proved for T_s <= {:.6g} s (bisection of the share lemmas, {} steps, unproved at {:.6g} s); "
      "closed form 1/(2 alpha) = {:.6g} s {}",
      ht.largest_proved, ht.bisection_steps, ht.smallest_unproved, ht.closed_form,
      ht.closed_form_confirmed ? "proved " + closed_form_how : std::string("not proved"));
  if (falsified) {
    e.status = ProofStatus::falsified;
    e.method = fmt::format("witness search ({}) over the mirrored pair, checked in exact arithmetic", found.found_by);
    e.margin = -found.max_violation.value_or(0.0);
    take_witness(e, *found.exact);
    // τ is a coordinate, not a quantity: the witness names it too
    const std::size_t tau = claim.variables.size() - 1;
    e.witness.emplace_back("tau", found.exact->coordinates.at(tau));
    e.witness_decimal.emplace_back("tau", verify::decimal_text(found.witness.at(tau).approx));
  } else if (proved_at_Ts) {
    e.status = ProofStatus::proved;
    e.method = fmt::format(
        "share lemmas: each robot's 2 T p^T v <= w h(p) under its condition, the truth in C and any heading, proved {}; "
        "their sum bounds h(p(tau)) = h(p) + tau dh/dt(0) + tau^2 |v2 - v1|^2 from below by 0 ({} boxes)",
        by_closed_form ? "at T = 1/(2 alpha) >= Ts (monotone in T) " + closed_form_how
                       : std::string("at T = Ts by interval branch and bound with v eliminated by duality"),
        e.boxes);
    e.margin = 0.0;
    e.coverage = 1.0;
    e.stopped_by = "complete";
    e.note = "the margin is attained (tau = 0 on the boundary of C)";
    const auto& lemmas = by_closed_form ? closed_form_lemmas : ts_lemmas;
    if (opt.record_proofs && !lemmas.empty()) {
      auto proof = share_lemmas_proof(claim, ps);
      proof->lemmas = lemmas;
      e.proof = proof;
    }
  } else {
    e.method = "share lemmas not proved within the budget and witness search (no violation found)";
    e.stopped_by = "box budget";
  }
  e.note += (e.note.empty() ? "" : "; ") + reach;
  // Without this the entry would read "complete" while its passes, its hold time and its box count depend on
  // the machine's speed (docs/certify.md, "Determinism").
  if (timed_out) {
    e.stopped_by = verify::kStoppedByTime;
    e.note += "; the time budget stopped a share-lemma pass: the hold time's bisection is cut short (raise --budget)";
  }
  if (found.stopped_by == verify::kStoppedByTime)
    e.note += "; the time budget stopped the witness search before its evaluation budget";
  e.seconds = since(t0);
  return e;
}

/// The parameter set as the entry sees it: with its share, the entry's robot holds w and the other 1 − w.
ParameterSet view_of(const ParameterSet& ps, const CertificateEntry& e) {
  return e.share ? with_share(ps, e.robot, *e.share) : ps;
}

/// Whether two claims are one statement. A claim reads its parameter set only through its constants, its
/// options and its coordinate box (make_claim, variables_of), so claims of one id that agree on these are the
/// same claim, whichever robot or share made them. The structs are compared field by field: the
/// static_asserts stop the build when a field is added, so that it is compared too.
bool same_claim(const verify::Claim& a, const verify::Claim& b) {
  static_assert(sizeof(ConditionParams<double>) == 11 * sizeof(double), "compare the new ConditionParams field");
  static_assert(sizeof(verify::ClaimConstants<double>) == sizeof(ConditionParams<double>) + 5 * sizeof(double),
                "compare the new ClaimConstants field");
  static_assert(sizeof(verify::ClaimOptions) == sizeof(bool), "compare the new ClaimOptions field");
  const ConditionParams<double>&x = a.constants.condition, &y = b.constants.condition;
  const bool same_condition = x.R == y.R && x.alpha == y.alpha && x.w == y.w && x.gamma == y.gamma && x.kb == y.kb &&
                              x.eta == y.eta && x.M == y.M && x.Mdot == y.Mdot && x.gamma_h == y.gamma_h &&
                              x.m1 == y.m1 && x.m2 == y.m2;
  const verify::ClaimConstants<double>&k = a.constants, &l = b.constants;
  const bool same_constants = same_condition && k.error_radius == l.error_radius && k.speed_bound == l.speed_bound &&
                              k.rho_max == l.rho_max && k.share_hold_time == l.share_hold_time &&
                              k.activation_range == l.activation_range;
  const auto same_variable = [](const verify::Variable& u, const verify::Variable& v) {
    return u.name == v.name && u.lo == v.lo && u.hi == v.hi;
  };
  return a.id == b.id && same_constants && a.options.truth_in_safe_set == b.options.truth_in_safe_set &&
         std::equal(a.variables.begin(), a.variables.end(), b.variables.begin(), b.variables.end(), same_variable);
}

/// A `<family>.sampled` entry left unknown is proved by the closed form when T_s ≤ 1/(2α) and this certificate
/// proved, for each robot of the pair whose constants differ, that robot's `<family>.everywhere` claim in the
/// entry's view (with --shares: the entry's robot at w, the other at 1 − w): there the share lemma follows from
/// the everywhere form, 2T_s pᵀv ≤ pᵀv/α ≤ w_i h(p) for pᵀv > 0 (h(p) ≥ 0), and the two lemmas sum to
/// h(p(τ)) ≥ 0 (docs/theory.md, "Safety between samples"). An entry serves as a lemma when its claim is that
/// lemma's claim (same_claim), whichever robot or share it is filed under: with shares and robots alike, the
/// other robot's lemma at 1 − w is the entry of robot 1 at share 1 − w. With record_proofs the entry's proof
/// names their files (siblings in the proof directory, not copies).
void close_sampled_by_everywhere(Certificate& cert) {
  for (CertificateEntry& e : cert.entries) {
    if (!e.hold_time || e.status != ProofStatus::unknown || e.hold_time->Ts > e.hold_time->closed_form) continue;
    const verify::ClaimId id = *verify::claim_from_name(e.id);
    const verify::ClaimId everywhere_id = everywhere_claim_of(verify::claim_family(id));
    const std::string everywhere(verify::claim_name(everywhere_id));
    const ParameterSet view = view_of(cert.params, e);
    std::vector<const CertificateEntry*> lemmas;
    for (int robot : verify::distinct_robots(view)) {
      const verify::Claim lemma = verify::make_claim(everywhere_id, view, robot);
      const auto o = std::find_if(cert.entries.begin(), cert.entries.end(), [&](const CertificateEntry& c) {
        return c.id == everywhere && c.status == ProofStatus::proved &&
               same_claim(verify::make_claim(everywhere_id, view_of(cert.params, c), c.robot), lemma);
      });
      if (o == cert.entries.end()) break;  // a lemma not proved here: the entry stays unknown
      lemmas.push_back(&*o);
    }
    if (lemmas.size() != verify::distinct_robots(view).size()) continue;
    const CertificateEntry* const proved = lemmas.front();
    if (cert.options.record_proofs &&
        std::all_of(lemmas.begin(), lemmas.end(), [](const CertificateEntry* l) { return l->proof != nullptr; })) {
      auto proof = share_lemmas_proof(verify::make_claim(id, view, e.robot), view);
      for (const CertificateEntry* l : lemmas) proof->lemma_files.push_back(proof_file_name(*l));
      e.proof = proof;
    }
    std::vector<std::string> named;  // the lemmas' entries: the robot and share each is filed under
    for (const CertificateEntry* l : lemmas)
      named.push_back(fmt::format("`{}`{}{}", everywhere, l->share ? fmt::format(" (w = {})", *l->share) : "",
                                  l->robot == 2 ? " of robot 2" : ""));
    e.status = ProofStatus::proved;
    e.method = fmt::format(
        "share lemmas at T = 1/(2 alpha) >= Ts (monotone in T), from {} proved in this certificate "
        "({}); their sum bounds h(p(tau)) from below by 0",
        fmt::join(named, " and "), proved->method);
    e.margin = 0.0;
    e.coverage = 1.0;
    e.stopped_by = "complete";
    HoldTime& ht = *e.hold_time;
    ht.closed_form_confirmed = true;
    if (ht.largest_proved < ht.closed_form) ht.largest_proved = ht.closed_form;
    if (ht.smallest_unproved <= ht.largest_proved) ht.smallest_unproved = 2.0 * ht.largest_proved;  // not tried
    e.note = fmt::format(
        "the margin is attained (tau = 0 on the boundary of C); held inputs: proved for T_s <= {:.6g} s "
        "(the closed form 1/(2 alpha), by {})",
        ht.largest_proved, fmt::join(named, " and "));
  }
}

/// `activation.range`: the witness search, then the closed form r* = 2R + eps + 2 s Ts decided exactly (its worst
/// case is the witness when it fails), confirmed on the claim by the prover at r* + 1 cm and the search at r* - 1 cm.
CertificateEntry decide_activation(const ParameterSet& ps, int robot, const CertifyOptions& opt, double seconds) {
  const auto t0 = Clock::now();
  constexpr double kResolution = 0.01;  // m
  CertificateEntry e;
  const verify::Claim claim = verify::make_claim(verify::ClaimId::activation_range, ps, robot);
  e.statement = claim.statement;
  verify::FalsifierOptions fo;
  fo.budget = opt.falsifier_budget;
  fo.seed = verify::claim_seed(opt.seed, claim.id, robot);
  fo.threads = 1;
  fo.deadline = verify::Deadline::after(0.5 * seconds);
  const verify::ClaimResult found = verify::falsify(claim, fo);
  e.seed = fo.seed;
  e.evaluations = found.evaluations;
  if (found.max_violation) e.margin_observed = -*found.max_violation;
  ProverOptions po;
  po.max_boxes = std::min<long>(opt.max_boxes, 400'000);
  po.max_seconds = std::max(1e-3, 0.5 * seconds);
  const ActivationRoom room = analyze_activation_room(ps, robot, kResolution, po, opt.falsifier_budget, fo.seed + 1);
  e.activation = room;
  e.boxes = room.boxes;
  const double d = verify::activation_closest_distance(claim.constants, ps.Ts);
  const std::string closed = fmt::format(
      "smallest safe activation range r* = 2R + eps + 2 s Ts = {:.6g} m (eps = {:.6g} m: {}; lever {:.6g} m: {}; s = {:.6g} m/s) "
      "against r_act = {:.6g} m; the prover {} the claim at r* + {:g} m and the witness search {} it at r* - {:g} m",
      room.smallest_safe, room.range_error, room.noise_text, room.lever, room.lever_text, room.speed,
      room.activation_range, room.above == ProofStatus::proved ? "proves" : "does not prove", kResolution,
      room.below == ProofStatus::falsified ? "breaks" : "does not break", kResolution);
  std::optional<verify::ExactEvaluation> worst;
  if (!room.holds) {
    // The closed form's worst case: measured range r_act with the error eps, both robots closing at s for Ts.
    double rho = std::max(0.0, ps.activation_range - claim.constants.error_radius);
    const double u = 2.0 * claim.constants.speed_bound;
    for (int tries = 0; tries < 8; ++tries, rho = std::nextafter(rho, std::numeric_limits<double>::infinity())) {
      const double tau = std::min(ps.Ts, rho / u);
      const std::array<double, 5> x{rho, claim.constants.error_radius, -u, 0.0, tau};
      verify::ExactEvaluation ev = verify::evaluate_exactly(claim, std::span<const double>(x));
      if (ev.counterexample()) {
        worst = std::move(ev);
        break;
      }
    }
  }
  if (found.verdict == verify::Verdict::falsified && found.exact) {
    e.status = ProofStatus::falsified;
    e.method = fmt::format("witness search ({}), checked in exact arithmetic", found.found_by);
    e.margin = -found.max_violation.value_or(0.0);
    take_witness(e, *found.exact);
  } else if (worst) {
    e.status = ProofStatus::falsified;
    e.method =
        "closed form (triangle inequality) decided in exact rational arithmetic (GMP); its worst case checked exactly";
    e.margin = -worst->violation;
    take_witness(e, *worst);
  } else if (room.holds) {
    e.status = ProofStatus::proved;
    e.method =
        "closed form (triangle inequality: |p + tau u| >= rho - tau |u| >= r_act - eps - 2 s Ts) decided in exact "
        "rational arithmetic (GMP)";
    e.margin = room.margin;  // (r_act − ε − 2sT_s)² − 4R², exactly, rounded down
    if (d - 2.0 * ps.R <= 1e-12) e.note = "the margin is attained (r_act = r*)";
    e.coverage = 1.0;
    e.stopped_by = "complete";
    if (opt.record_proofs) e.proof = claim_proof("closed-form", claim, ps);  // its data: e.activation, ps's tags
  } else {
    e.method = "closed form fails but its worst case was not confirmed exactly";
  }
  e.note += (e.note.empty() ? "" : "; ") + closed;
  e.seconds = since(t0);
  return e;
}

/// The inclusion along the set's decaying M(t), in words.
std::string iss_decay_text(const ParameterSet& ps, const verify::InclusionOverDecay& d) {
  return fmt::format(
      "along M(t) = {:.6g} exp(-{:.6g} t) (Mdot = -lambda M, Remark 3's form) the inclusion (4.11) holds while M(t) >= "
      "4R/(2 gamma_h - 1) = {:.6g} and first fails at t = {:.6g} s",
      ps.iss_M, d.lambda, d.M_threshold, d.failure_time);
}

CertificateEntry decide_assumption(const std::string& id, const ParameterSet& ps, bool record_proof) {
  const auto t0 = Clock::now();
  CertificateEntry e;
  e.id = id;
  const AssumptionResult a = id == kKbBall ? check_kb_ball(ps) : check_weights(ps);
  e.statement = a.statement;
  e.status = a.holds ? ProofStatus::proved : ProofStatus::falsified;
  e.method = "exact rational arithmetic (GMP)";
  e.margin = a.margin;
  e.witness = a.witness;
  e.note = a.evidence;
  e.coverage = 1.0;
  if (record_proof && a.holds) {
    auto proof = std::make_shared<ClaimProof>();
    proof->kind = "assumption";
    proof->assumption = a;
    e.proof = proof;
  }
  e.seconds = since(t0);
  return e;
}

CertificateEntry decide_feasibility(Family f, const ParameterSet& ps, int robot, const CertifyOptions& opt,
                                    double seconds, FeasibilityRegion& region) {
  const auto t0 = Clock::now();
  CertificateEntry e;
  region = analyze_qp_feasibility(f, ps, robot);
  e.statement = fmt::format(
      "the {} filter's QP has an admissible solution at every estimate outside the collision disc: for 2R <= |p_hat| <= "
      "rho_max some v in U_ad satisfies the family's half-plane a(p_hat)^T v <= b(p_hat)",
      family_name(f));
  ProverOptions po;
  po.max_boxes = opt.max_boxes;
  po.max_seconds = seconds;
  std::shared_ptr<ClaimProof> proof;
  if (opt.record_proofs) {
    proof = std::make_shared<ClaimProof>();
    proof->kind = "qp-feasible";
    proof->family = f;
    proof->constants.condition = family_constants(f, ps, robot);
    proof->constants.rho_max = ps.rho_max;
    proof->constants.speed_bound = ps.kb;
    proof->v_box = ps.limits.v;
    proof->Ts = ps.Ts;
    po.record = &proof->record;
  }
  const ProverResult r = prove_qp_feasible(f, ps, robot, po);
  if (r.status == ProofStatus::proved) e.proof = proof;
  e.status = r.status;
  e.coverage = r.coverage;
  e.stopped_by = r.stopped_by;
  e.boxes = r.boxes;
  if (r.status == ProofStatus::proved) {
    e.method = fmt::format("interval branch and bound over p_hat (CGAL Interval_nt, {} boxes)", r.boxes);
    e.margin = r.certified_margin;
  } else if (r.status == ProofStatus::falsified) {
    e.method = "interval branch and bound; the witness's sign checked in interval arithmetic at the point";
    if (r.exact) {
      take_witness(e, *r.exact);
      e.margin = -r.exact->violation;
    }
    // A more telling witness than the first box found: the estimate just outside the collision disc
    // in the worst direction, where the margin is most negative (checked the same way).
    const double th = region.worst_direction_deg * std::numbers::pi / 180.0;
    const double r2 = region.two_R * (1.0 + 1e-12);
    const verify::ExactEvaluation at_disc =
        check_qp_feasibility_at(f, ps, robot, Vec2(r2 * std::cos(th), r2 * std::sin(th)));
    if (at_disc.counterexample() && (!e.margin || -at_disc.violation < *e.margin)) {
      take_witness(e, at_disc);
      e.margin = -at_disc.violation;
    }
  } else {
    e.method = "interval branch and bound (budget exhausted)";
  }
  e.note = fmt::format(
      "sampled over {} directions: infeasible up to |p_hat| = {:.4g} in the worst direction ({:.1f} deg), in every direction up "
      "to {:.4g}; 2R = {:.4g}, 2R - gamma = {:.4g}",
      region.directions, region.infeasible_radius_worst, region.worst_direction_deg, region.infeasible_radius_best,
      region.two_R, region.two_R_minus_gamma);
  e.seconds = since(t0);
  return e;
}

CertificateEntry decide_joint(Family f, const ParameterSet& ps, int robot, const CertifyOptions& opt, double seconds,
                              JointFeasibility& joint) {
  const auto t0 = Clock::now();
  ProverOptions po;
  po.max_boxes = opt.max_boxes;
  po.max_seconds = seconds;
  joint = decide_joint_feasibility(f, ps, robot, {.k_max = opt.joint_k_max, .distance = opt.joint_distance}, po);
  CertificateEntry e;
  e.statement = fmt::format(
      "with up to k = {} neighbours whose estimates all lie at distance >= d = {:.6g} (d <= |p_hat_j| <= rho_max, any "
      "directions), the {} filter's QP keeps an admissible input: some v in U_ad satisfies every neighbour's half-plane "
      "a(p_hat_j)^T v <= b(p_hat_j)",
      joint.k_max, joint.distance, family_name(f));
  e.status = joint.status;
  e.method = joint.method;
  e.margin = joint.margin;
  e.coverage = joint.coverage;
  e.stopped_by = joint.stopped_by;
  e.boxes = joint.boxes;
  if (joint.exact) take_witness(e, *joint.exact);
  e.note = fmt::format(
      "largest k proved: {}{}; crowding limit d* = {} (b(d*) = 0: closer neighbours on two opposite "
      "sides leave no admissible input)",
      joint.largest_proved_k, joint.failing_k ? fmt::format(", fails at k = {}", *joint.failing_k) : std::string(),
      joint.crowding_limit ? fmt::format("{:.6g}", *joint.crowding_limit) : std::string("beyond rho_max"));
  e.seconds = since(t0);
  return e;
}

}  // namespace

std::vector<std::string> selectable_claim_ids() {
  std::vector<std::string> ids;
  for (Family f : feasibility_families()) ids.push_back(kJointPrefix + std::string(family_name(f)));
  return ids;
}

std::vector<std::string> certificate_claim_ids() {
  std::vector<std::string> ids;
  for (verify::ClaimId id : verify::all_claim_ids()) ids.emplace_back(verify::claim_name(id));
  ids.emplace_back(kKbBall);
  ids.emplace_back(kWeights);
  for (Family f : feasibility_families()) ids.push_back(feasible_id(f));
  return ids;
}

int Certificate::count(ProofStatus s) const {
  return static_cast<int>(std::count_if(entries.begin(), entries.end(), [s](const auto& e) { return e.status == s; }));
}

int Certificate::exit_status() const {
  if (count(ProofStatus::falsified) > 0) return 1;
  if (count(ProofStatus::unknown) > 0) return 3;
  return 0;
}

Certificate certify_parameter_set(const ParameterSet& ps, const std::string& parameter_file,
                                  const CertifyOptions& opt) {
  const auto t0 = Clock::now();
  Certificate cert;
  cert.parameter_file = parameter_file;
  cert.params = ps;
  cert.options = opt;
  cert.iss_decay = verify::thm5_inclusion_over_decay(ps);
  std::vector<std::string> all = certificate_claim_ids();
  std::vector<std::string> requested = opt.claims.empty() ? all : opt.claims;
  for (const auto& id : selectable_claim_ids()) all.push_back(id);
  for (const auto& id : requested)
    if (std::find(all.begin(), all.end(), id) == all.end())
      throw InputError("--claims", "", fmt::format("expected claim ids from: {}; got '{}'", fmt::join(all, ", "), id));

  std::vector<double> shares;  // distinct, in the order given
  for (double w : opt.shares) {
    if (!(w >= 0.0 && w <= 1.0))
      throw InputError("--shares", "",
                       fmt::format("expected shares w in [0, 1] (the robot's w_ij; w_ji = 1 - w), got {}", w));
    if (std::find(shares.begin(), shares.end(), w) == shares.end()) shares.push_back(w);
  }
  std::vector<Task> tasks;
  // With shares, a robot's share is set per task, so robots differ only by their error bound.
  const std::vector<int> robots =
      shares.empty() || ps.gamma[0] != ps.gamma[1] ? verify::distinct_robots(ps) : std::vector<int>{1};
  for (const auto& id : all) {
    if (std::find(requested.begin(), requested.end(), id) == requested.end()) continue;
    if (id == kKbBall || id == kWeights) {
      tasks.push_back({id, 0, {}});
      continue;
    }
    for (int robot : robots) {
      if (shares.empty() || !depends_on_share(id)) {
        tasks.push_back({id, robot, {}});
        continue;
      }
      for (double w : shares) tasks.push_back({id, robot, w});
    }
  }
  cert.per_claim_seconds = opt.budget_seconds / static_cast<double>(std::max<std::size_t>(1, tasks.size()));
  cert.entries.resize(tasks.size());
  std::vector<std::optional<FeasibilityRegion>> regions(tasks.size());
  std::vector<std::optional<JointFeasibility>> joints(tasks.size());
  if (!(opt.joint_k_max >= 1 && opt.joint_k_max <= kMaxQpHalfPlanes))
    throw InputError("--joint-k", "",
                     fmt::format("expected an integer from 1 to {}, got {}", kMaxQpHalfPlanes, opt.joint_k_max));
  if (opt.joint_distance && !(*opt.joint_distance > 0 && *opt.joint_distance <= ps.rho_max))
    throw InputError("--joint-distance", "",
                     fmt::format("expected metres in (0, rho_max = {}], got {}", ps.rho_max, *opt.joint_distance));

  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&] {
    for (std::size_t i = next++; i < tasks.size(); i = next++) {
      if (opt.stop && opt.stop->load()) return;
      try {
        const Task& t = tasks[i];
        const ParameterSet pst = t.share ? with_share(ps, t.robot, *t.share) : ps;  // the task's view of the set
        CertificateEntry e;
        if (t.id == kKbBall || t.id == kWeights) {
          e = decide_assumption(t.id, pst, opt.record_proofs);
        } else if (t.id.rfind(kFeasiblePrefix, 0) == 0) {
          const Family f = *family_from_name(t.id.substr(kFeasiblePrefix.size()));
          FeasibilityRegion region;
          e = decide_feasibility(f, pst, t.robot, opt, cert.per_claim_seconds, region);
          region.share = t.share;
          regions[i] = region;
        } else if (t.id.rfind(kJointPrefix, 0) == 0) {
          JointFeasibility joint;
          e = decide_joint(*family_from_name(t.id.substr(kJointPrefix.size())), pst, t.robot, opt,
                           cert.per_claim_seconds, joint);
          joint.share = t.share;
          joints[i] = joint;
        } else if (t.id == verify::claim_name(verify::ClaimId::activation_range)) {
          e = decide_activation(pst, t.robot, opt, cert.per_claim_seconds);
        } else if (verify::claim_form(*verify::claim_from_name(t.id)) == verify::ClaimForm::sampled) {
          e = decide_sampled(*verify::claim_from_name(t.id), pst, t.robot, opt, cert.per_claim_seconds);
        } else {
          e = decide_pointwise(*verify::claim_from_name(t.id), pst, t.robot, opt, cert.per_claim_seconds);
        }
        e.id = t.id;
        e.robot = t.robot;
        e.share = t.share;
        cert.entries[i] = std::move(e);
      } catch (...) {
        std::lock_guard lock(failure_mutex);
        if (!failure) failure = std::current_exception();
      }
      const int d = ++done;
      if (opt.progress) {
        std::lock_guard lock(progress_mutex);
        opt.progress(d, static_cast<int>(tasks.size()));
      }
    }
  };
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t n_threads =
      std::min<std::size_t>(tasks.size(), opt.threads > 0 ? static_cast<std::size_t>(opt.threads) : hw);
  if (n_threads <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (std::size_t k = 0; k < n_threads; ++k) pool.emplace_back(worker);
    for (auto& th : pool) th.join();
  }
  if (failure) std::rethrow_exception(failure);
  for (auto& r : regions)
    if (r) cert.feasibility.push_back(std::move(*r));
  if (cert.iss_decay)
    for (auto& e : cert.entries)
      if (e.id == "thm5.inclusion") e.note += (e.note.empty() ? "" : "; ") + iss_decay_text(ps, *cert.iss_decay);
  for (auto& j : joints)
    if (j) cert.joint.push_back(std::move(*j));
  close_sampled_by_everywhere(cert);
  cert.seconds = since(t0);
  return cert;
}

// ---------------------------------------------------------------------------------------------
// JSON and Markdown

namespace {

nlohmann::json optional_number(const std::optional<double>& x) {
  return x ? nlohmann::json(*x) : nlohmann::json(nullptr);
}

nlohmann::json sides_json(const verify::ExactSides& s) {
  return {{"name", s.name}, {"lhs", s.lhs}, {"rhs", s.rhs}, {"holds", s.holds}, {"by_construction", s.by_construction}};
}

/// A schema value as JSON: the shape of its YAML (docs/parameters.md).
nlohmann::json parameter_json(const ParameterKey& k, const ParameterValue& v) {
  const auto& x = v.numbers;
  switch (k.shape) {
    case ParameterShape::text: return v.text;
    case ParameterShape::number: return x.at(0);
    case ParameterShape::pair:
    case ParameterShape::interval: return {x.at(0), x.at(1)};
    case ParameterShape::box: return {{x.at(0), x.at(1)}, {x.at(2), x.at(3)}};
    case ParameterShape::tags: {
      nlohmann::json t = nlohmann::json::array();
      for (std::size_t i = 0; i + 1 < x.size(); i += 2) t.push_back({x[i], x[i + 1]});
      return t;
    }
    case ParameterShape::noise: {
      nlohmann::json n = {{"kind", v.text}};
      if (!x.empty()) n[v.text == "uniform" ? "half_width" : "sigma"] = x.at(0);
      return n;
    }
  }
  return nullptr;
}

/// Every key of the parameter schema, nested as in the file, plus the shares as written.
nlohmann::json params_json(const ParameterSet& ps) {
  nlohmann::json j = nlohmann::json::object();
  for (const ParameterKey& k : parameter_schema()) {
    std::string pointer = fmt::format("/{}", k.key);  // (not "/" + string: GCC 12's -Wrestrict misfires on it)
    std::replace(pointer.begin(), pointer.end(), '.', '/');
    j[nlohmann::json::json_pointer(pointer)] = parameter_json(k, k.get(ps));
  }
  j["safety"]["w_as_written"] = {ps.w_text[0], ps.w_text[1]};
  return j;
}

std::string statuses_line(const Certificate& c) {
  return fmt::format("{} proved, {} falsified, {} unknown", c.count(ProofStatus::proved),
                     c.count(ProofStatus::falsified), c.count(ProofStatus::unknown));
}

std::string label(const CertificateEntry& e) {
  if (e.robot <= 0) return e.id;
  return e.share ? fmt::format("{} (robot {}, w = {})", e.id, e.robot, *e.share)
                 : fmt::format("{} (robot {})", e.id, e.robot);
}

std::string robot_text(int robot, const std::optional<double>& share) {
  return share ? fmt::format("{} (w = {})", robot, *share) : fmt::format("{}", robot);
}

/// One side of an inequality at a witness, for a reader: the decimal of an exact value (the exact value
/// is in certificate.json), an interval enclosure as it is.
std::string readable_side(const std::string& exact, double approx) {
  return !exact.empty() && exact.front() == '[' ? exact : verify::decimal_text(approx);
}

std::string margin_text(const CertificateEntry& e) {
  if (!e.margin) return "-";
  const double m = *e.margin + 0.0;  // no "-0"
  if (e.status == ProofStatus::proved) return fmt::format(">= {:.4g}", m);
  return fmt::format("{:.4g}", m);
}

}  // namespace

nlohmann::json to_json(const Certificate& c) {
  nlohmann::json claims = nlohmann::json::array();
  for (const auto& e : c.entries) {
    nlohmann::json w = nlohmann::json::object(), wd = nlohmann::json::object();
    for (const auto& [k, v] : e.witness) w[k] = v;
    for (const auto& [k, v] : e.witness_decimal) wd[k] = v;
    nlohmann::json j = {{"id", e.id},
                        {"robot", e.robot > 0 ? nlohmann::json(e.robot) : nlohmann::json(nullptr)},
                        {"share", optional_number(e.share)},
                        {"status", std::string(proof_status_name(e.status))},
                        {"method", e.method},
                        {"margin", optional_number(e.margin)},
                        {"margin_observed", optional_number(e.margin_observed)},
                        {"witness", e.witness.empty() ? nlohmann::json(nullptr) : w},
                        {"witness_decimal", e.witness_decimal.empty() ? nlohmann::json(nullptr) : wd},
                        {"coverage", e.coverage},
                        {"stopped_by", e.stopped_by},
                        {"boxes", e.boxes},
                        {"evaluations", e.evaluations},
                        {"seed", e.seed},
                        {"seconds", e.seconds},
                        {"statement", e.statement},
                        {"note", e.note}};
    if (e.hold_time)
      j["hold_time"] = {{"Ts", e.hold_time->Ts},
                        {"closed_form", e.hold_time->closed_form},
                        {"closed_form_confirmed", e.hold_time->closed_form_confirmed},
                        {"largest_proved", e.hold_time->largest_proved},
                        {"smallest_unproved", e.hold_time->smallest_unproved},
                        {"bisection_steps", e.hold_time->bisection_steps}};
    if (e.activation)
      j["activation"] = {{"activation_range", e.activation->activation_range},
                         {"smallest_safe", e.activation->smallest_safe},
                         {"holds", e.activation->holds},
                         {"range_error", e.activation->range_error},
                         {"range_noise", e.activation->noise},
                         {"range_noise_bounded", e.activation->noise_bounded},
                         {"tag_lever", e.activation->lever},
                         {"speed", e.activation->speed},
                         {"Ts", e.activation->Ts},
                         {"resolution", e.activation->resolution},
                         {"proved_above", e.activation->above == ProofStatus::proved},
                         {"falsified_below", e.activation->below == ProofStatus::falsified}};
    if (e.exact) {
      nlohmann::json hyps = nlohmann::json::array();
      for (const auto& h : e.exact->hypotheses) hyps.push_back(sides_json(h));
      j["witness_check"] = {{"hypotheses", hyps},
                            {"conclusion", sides_json(e.exact->conclusion)},
                            {"violation", e.exact->violation_exact}};
    }
    claims.push_back(j);
  }
  nlohmann::json feas = nlohmann::json::array();
  for (const auto& r : c.feasibility)
    feas.push_back({{"family", std::string(family_name(r.family))},
                    {"robot", r.robot},
                    {"share", optional_number(r.share)},
                    {"infeasible_radius",
                     {{"worst", r.infeasible_radius_worst},
                      {"worst_direction_deg", r.worst_direction_deg},
                      {"best", r.infeasible_radius_best},
                      {"best_direction_deg", r.best_direction_deg}}},
                    {"two_R", r.two_R},
                    {"two_R_minus_gamma", r.two_R_minus_gamma},
                    {"directions_sampled", r.directions}});
  nlohmann::json joint = nlohmann::json::array();
  for (const auto& r : c.joint) {
    nlohmann::json w = nlohmann::json::array();
    for (const Vec2& p : r.witness) w.push_back({p(0), p(1)});
    joint.push_back({{"family", std::string(family_name(r.family))},
                     {"robot", r.robot},
                     {"share", optional_number(r.share)},
                     {"distance", r.distance},
                     {"k_max", r.k_max},
                     {"status", std::string(proof_status_name(r.status))},
                     {"largest_proved_k", r.largest_proved_k},
                     {"failing_k", r.failing_k ? nlohmann::json(*r.failing_k) : nlohmann::json(nullptr)},
                     {"witness_neighbours", r.witness.empty() ? nlohmann::json(nullptr) : w},
                     {"crowding_limit", optional_number(r.crowding_limit)}});
  }
  return {{"schema", kCertificateSchema},
          {"tool", {{"name", "relsafe"}, {"version", kVersion}}},
          {"parameter_file", c.parameter_file},
          {"parameter_set", params_json(c.params)},
          {"options",
           {{"claims", c.options.claims.empty() ? nlohmann::json("all") : nlohmann::json(c.options.claims)},
            {"budget_seconds", c.options.budget_seconds},
            {"per_claim_seconds", c.per_claim_seconds},
            {"max_boxes_per_claim", c.options.max_boxes},
            {"falsifier_budget", c.options.falsifier_budget},
            {"seed", c.options.seed},
            {"shares", c.options.shares}}},
          {"summary",
           {{"proved", c.count(ProofStatus::proved)},
            {"falsified", c.count(ProofStatus::falsified)},
            {"unknown", c.count(ProofStatus::unknown)},
            {"exit_status", c.exit_status()}}},
          {"claims", claims},
          {"qp_feasibility", feas},
          {"iss_decay", c.iss_decay ? nlohmann::json{{"M_of_t", "M exp(-lambda t)"},
                                                     {"M", c.params.iss_M},
                                                     {"lambda", c.iss_decay->lambda},
                                                     {"inclusion_threshold_M", c.iss_decay->M_threshold},
                                                     {"inclusion_failure_time", c.iss_decay->failure_time}}
                                    : nlohmann::json(nullptr)},
          {"qp_joint", joint},
          {"seconds", c.seconds}};
}

std::string to_markdown(const Certificate& c, const std::string& figure) {
  std::string md;
  md += fmt::format("# Certificate: {}\n\n", c.params.name);
  md +=
      fmt::format("Parameter file `{}`, relsafe {}, schema `{}`.  \n", c.parameter_file, kVersion, kCertificateSchema);
  md += fmt::format(
      "Budget {:g} s ({:.3g} s per claim, at most {} prover boxes per pass of a claim), witness-search seed {}, "
      "{:.1f} s in all.\n\n",
      c.options.budget_seconds, c.per_claim_seconds, c.options.max_boxes, c.options.seed, c.seconds);
  md += fmt::format("**{}** — exit status {}.\n\n", statuses_line(c), c.exit_status());
  md +=
      "Verdicts: *proved* — soundly, over the whole domain; *falsified* — a witness checked in exact arithmetic; "
      "*unknown* — the budget ran out (coverage = the share of the domain decided). The margin is how far the claim "
      "is from failing, in the units of its conclusion (certified lower bound when proved; the witness's violation, "
      "negated, when falsified).\n\n";
  if (c.iss_decay)
    md += fmt::format(
        "**Decaying ISS bound.** The set's Mdot < 0 is read as M(t) = {:.6g} exp(-{:.6g} t); the "
        "inclusion (4.11) behind Theorem 5 holds while M(t) >= 4R/(2 gamma_h - 1) = {:.6g} and first "
        "fails at **t = {:.6g} s** (`thm5.inclusion` is decided at t = 0).\n\n",
        c.params.iss_M, c.iss_decay->lambda, c.iss_decay->M_threshold, c.iss_decay->failure_time);
  md += "| claim | verdict | margin | coverage | method | s |\n|---|---|---|---|---|---|\n";
  for (const auto& e : c.entries)
    md += fmt::format("| `{}` | **{}** | {} | {:.4g}% | {} | {:.2f} |\n", label(e), proof_status_name(e.status),
                      margin_text(e), 100.0 * e.coverage, e.method, e.seconds);
  bool any_hold = false;
  for (const auto& e : c.entries) any_hold = any_hold || e.hold_time.has_value();
  if (any_hold) {
    md += fmt::format(
        "\n## Safety between samples\n\nInputs held over [t, t + T_s]; the verdicts above are at the set's T_s = "
        "{:g} s. Largest T_s proved: both robots' share lemmas proved there (a bisection between the closed "
        "form 1/(2 alpha), the set's T_s and their doubles; the last two columns bracket the bisection's "
        "resolution, and the true limit may lie above the unproved end).\n\n",
        c.params.Ts);
    md += "| claim | verdict at T_s | largest T_s proved | unproved at | 1/(2 alpha) |\n|---|---|---|---|---|\n";
    for (const auto& e : c.entries)
      if (e.hold_time)
        md += fmt::format("| `{}` | {} | {:.6g} s | {:.6g} s | {:.6g} s ({}) |\n", label(e),
                          proof_status_name(e.status), e.hold_time->largest_proved, e.hold_time->smallest_unproved,
                          e.hold_time->closed_form, e.hold_time->closed_form_confirmed ? "proved" : "not proved");
  }
  for (const auto& e : c.entries)
    if (e.activation)
      md += fmt::format(
          "\n## Activation range\n\nThe filters act below a measured range r_act = {:.6g} m. With them "
          "inactive over one T_s = {:g} s (both robots at up to s = {:.6g} m/s, any headings) and the worst "
          "range error eps = {:.6g} m, the smallest safe activation range is **r* = 2R + eps + 2 s T_s = "
          "{:.6g} m**: r_act is {} (`{}` {}; r* confirmed to +/- {:g} m: {} above, {} below).\n",
          e.activation->activation_range, e.activation->Ts, e.activation->speed, e.activation->range_error,
          e.activation->smallest_safe, e.activation->holds ? "enough" : "**not** enough", label(e),
          proof_status_name(e.status), e.activation->resolution,
          e.activation->above == ProofStatus::proved ? "proved" : "not proved",
          e.activation->below == ProofStatus::falsified ? "falsified" : "not falsified");
  md += "\n## Claims\n\n";
  for (const auto& e : c.entries) {
    md += fmt::format("### `{}` — {}\n\n{}\n\n", label(e), proof_status_name(e.status), e.statement);
    md += fmt::format("- method: {}\n- margin: {}", e.method, margin_text(e));
    if (e.margin_observed) md += fmt::format(" (the witness search's closest approach: {:.4g})", *e.margin_observed);
    md += fmt::format("\n- coverage: {:.6g}% of the domain, {} boxes, {} witness-search evaluations, {:.3f} s\n",
                      100.0 * e.coverage, e.boxes, e.evaluations, e.seconds);
    if (!e.note.empty()) md += fmt::format("- note: {}\n", e.note);
    if (!e.witness.empty()) {
      const bool decimals = !e.witness_decimal.empty();
      md += decimals ? "- witness (decimals; the exact rationals are in certificate.json):" : "- witness:";
      for (const auto& [k, v] : decimals ? e.witness_decimal : e.witness) md += fmt::format(" `{} = {}`", k, v);
      md += "\n";
    }
    if (e.exact) {
      md += "\n| inequality at the witness | lhs | rhs | holds (decided exactly) |\n|---|---|---|---|\n";
      for (const auto& h : e.exact->hypotheses)
        md += fmt::format("| {} | {} | {} | {} |\n", h.name, readable_side(h.lhs, h.lhs_approx),
                          readable_side(h.rhs, h.rhs_approx), h.holds ? "yes" : "**no**");
      const auto& k = e.exact->conclusion;
      md += fmt::format("| conclusion: {} | {} | {} | {} |\n", k.name, readable_side(k.lhs, k.lhs_approx),
                        readable_side(k.rhs, k.rhs_approx), k.holds ? "yes" : "**no**");
    }
    md += "\n";
  }
  if (!c.feasibility.empty()) {
    md += "## QP feasibility\n\n";
    md +=
        "Where no admissible velocity satisfies a family's half-plane, the filter has no answer. The families are "
        "rotation invariant up to the box U_ad, so the infeasible region is given by radius: *worst* — the largest "
        "|p_hat| at which some direction is infeasible; *best* — the largest |p_hat| up to which every direction is. "
        "An estimate outside the collision disc (|p_hat| >= 2R) with no admissible input is what must not happen "
        "before flight.\n\n";
    md +=
        "| family | robot | infeasible radius, worst (direction) | every direction up to | 2R | 2R - gamma |\n|---|---|---|---|---|---|\n";
    for (const auto& r : c.feasibility)
      md += fmt::format("| {} | {} | {:.4g} m ({:.1f} deg) | {:.4g} m | {:.4g} | {:.4g} |\n", family_name(r.family),
                        robot_text(r.robot, r.share), r.infeasible_radius_worst, r.worst_direction_deg,
                        r.infeasible_radius_best, r.two_R, r.two_R_minus_gamma);
    if (!figure.empty())
      md += fmt::format(
          "\n![feasibility margin by radius]({})\n\nThe figure plots, for each family, the feasibility margin "
          "b(p_hat) - min over U_ad of a(p_hat)^T v against |p_hat|, minimised and maximised over the direction; "
          "the QP is infeasible where it is negative.\n",
          figure);
  }
  if (!c.joint.empty()) {
    md += "## Joint feasibility (crowding)\n\n";
    md +=
        "With k neighbours whose estimates all lie at distance >= d, in any directions, is some v in U_ad admitted by "
        "every neighbour's half-plane? Where b >= 0 beyond d, v = 0 is (every k); where b < 0, two neighbours on "
        "opposite sides leave no input (k = 2). The crowding limit d* solves b(d*) = 0.\n\n";
    md +=
        "| family | robot | d | verdict | largest k proved | fails at k | witness neighbours (p_hat_j) | crowding limit d* "
        "|\n|---|---|---|---|---|---|---|---|\n";
    for (const auto& r : c.joint) {
      std::string w = "-";
      if (!r.witness.empty()) {
        w.clear();
        for (const Vec2& p : r.witness) w += fmt::format("{}({:.6g}, {:.6g})", w.empty() ? "" : ", ", p(0), p(1));
      }
      md += fmt::format("| {} | {} | {:.4g} | **{}** | {} of {} | {} | {} | {} |\n", family_name(r.family),
                        robot_text(r.robot, r.share), r.distance, proof_status_name(r.status), r.largest_proved_k,
                        r.k_max, r.failing_k ? fmt::format("{}", *r.failing_k) : std::string("-"), w,
                        r.crowding_limit ? fmt::format("{:.6g} m", *r.crowding_limit) : std::string("beyond rho_max"));
    }
    md += "\n";
  }
  return md;
}

}  // namespace relsafe::certify
