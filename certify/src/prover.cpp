#include "relsafe/certify/prover.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "relsafe/certify/interval.hpp"
#include "relsafe/verify/claim_functions.hpp"

namespace relsafe::certify {

std::string_view proof_status_name(ProofStatus s) {
  switch (s) {
    case ProofStatus::proved: return "proved";
    case ProofStatus::falsified: return "falsified";
    case ProofStatus::unknown: return "unknown";
  }
  return "unknown";
}

namespace {

constexpr int kMaxDim = 6;

struct Box {
  std::array<double, kMaxDim> lo{}, hi{};
};

enum class BoxOutcome { vacuous, holds, violates, margin_not_met, split };

struct Evaluated {
  BoxOutcome outcome = BoxOutcome::split;
  double violation_hi = 0.0;  ///< upper bound of the violation on the box (outcome holds)
};

/// Decides one box in interval arithmetic. Must run under a RoundingGuard.
Evaluated decide(const BoxProblem& problem, const Box& box, int n, double required_margin) {
  std::array<Interval, kMaxDim> x;
  for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = Interval(box.lo[static_cast<std::size_t>(i)], box.hi[static_cast<std::size_t>(i)]);
  const verify::ClaimValues<Interval> v = problem.evaluate(x.data());
  bool all_hold = true;
  for (int i = 0; i < v.num_hypotheses; ++i) {
    const auto& h = v.hypotheses[static_cast<std::size_t>(i)];
    if (h.by_construction) continue;  // an identity of the coordinates (e.g. |p| = 2R on the circle chart)
    if (certainly_gt(h.lhs, h.rhs)) return {BoxOutcome::vacuous, 0.0};
    if (!certainly_le(h.lhs, h.rhs)) all_hold = false;
  }
  const Interval violation = v.conclusion.lhs - v.conclusion.rhs;
  if (violation.hi() <= -required_margin) return {BoxOutcome::holds, violation.hi()};
  if (all_hold && violation.lo() > 0.0) return {BoxOutcome::violates, violation.lo()};
  if (required_margin > 0.0 && all_hold && violation.hi() <= 0.0) return {BoxOutcome::margin_not_met, violation.hi()};
  return {BoxOutcome::split, 0.0};
}

}  // namespace

BoxEnclosure enclose(const verify::Claim& claim, const std::vector<double>& lo, const std::vector<double>& hi) {
  const int n = verify::claim_dimension(claim.id);
  if (n <= 0 || n > kMaxDim || static_cast<int>(lo.size()) != n || static_cast<int>(hi.size()) != n)
    throw std::invalid_argument("certify::enclose: box of the wrong dimension for " + std::string(verify::claim_name(claim.id)));
  BoxEnclosure out;
  RoundingGuard guard;
  const auto k = claim.constants.cast<Interval>();
  std::array<Interval, kMaxDim> x;
  for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = Interval(lo[static_cast<std::size_t>(i)], hi[static_cast<std::size_t>(i)]);
  const auto v = verify::evaluate_claim(claim.id, k, claim.options, x.data());
  for (int i = 0; i < v.num_hypotheses; ++i) {
    const auto& h = v.hypotheses[static_cast<std::size_t>(i)];
    const Interval s = h.lhs - h.rhs;
    out.hypothesis_slack.emplace_back(s.lo(), s.hi());
  }
  const Interval viol = v.conclusion.lhs - v.conclusion.rhs;
  out.violation = {viol.lo(), viol.hi()};
  return out;
}

ProverResult prove(const BoxProblem& problem, const ProverOptions& opt) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  ProverResult r;
  const int n = static_cast<int>(problem.lo.size());
  if (n <= 0 || n > kMaxDim || problem.hi.size() != problem.lo.size())
    throw std::invalid_argument("certify::prove: a box of 1 to 6 coordinates is required");

  std::array<double, kMaxDim> domain_width{};
  Box root;
  for (int i = 0; i < n; ++i) {
    const auto s = static_cast<std::size_t>(i);
    root.lo[s] = problem.lo[s];
    root.hi[s] = problem.hi[s];
    domain_width[s] = root.hi[s] - root.lo[s];
  }
  auto relative_volume = [&](const Box& b) {
    double vol = 1.0;
    for (int i = 0; i < n; ++i) {
      const auto s = static_cast<std::size_t>(i);
      if (domain_width[s] > 0) vol *= (b.hi[s] - b.lo[s]) / domain_width[s];
    }
    return vol;
  };

  std::vector<Box> stack;
  stack.reserve(4096);
  // Branch points of coordinate 0 first (the circle chart at c = ±1): pieces pushed so that the
  // lowest is processed first.
  {
    std::vector<double> cuts;
    for (double c : problem.cuts_of_first)
      if (c > root.lo[0] && c < root.hi[0]) cuts.push_back(c);
    std::sort(cuts.begin(), cuts.end());
    cuts.push_back(root.hi[0]);
    std::vector<Box> pieces;
    double from = root.lo[0];
    for (double c : cuts) {
      Box b = root;
      b.lo[0] = from;
      b.hi[0] = c;
      pieces.push_back(b);
      from = c;
    }
    for (auto it = pieces.rbegin(); it != pieces.rend(); ++it) stack.push_back(*it);
  }
  double decided_volume = 0.0, unresolved_volume = 0.0;
  double sup_violation = -std::numeric_limits<double>::infinity();
  r.stopped_by = "complete";
  std::optional<RoundingGuard> guard(std::in_place);
  while (!stack.empty()) {
    if (r.boxes >= opt.max_boxes) {
      r.stopped_by = "box budget";
      break;
    }
    if (opt.max_seconds > 0 && (r.boxes & 1023) == 0 &&
        std::chrono::duration<double>(clock::now() - t0).count() > opt.max_seconds) {
      r.stopped_by = "time budget";
      break;
    }
    const Box box = stack.back();
    stack.pop_back();
    ++r.boxes;
    Evaluated e;
    try {
      e = decide(problem, box, n, opt.required_margin);
    } catch (const UndecidedBranch&) {
      ++r.undecided_branches;
      e.outcome = BoxOutcome::split;
    }
    if (e.outcome == BoxOutcome::vacuous) {
      ++r.discharged_by_hypotheses;
      decided_volume += relative_volume(box);
      continue;
    }
    if (e.outcome == BoxOutcome::holds) {
      ++r.discharged_by_conclusion;
      decided_volume += relative_volume(box);
      sup_violation = std::max(sup_violation, e.violation_hi);
      continue;
    }
    if (e.outcome == BoxOutcome::margin_not_met) {
      // a small box of points that satisfy the hypotheses with less than the required margin
      double widest = 0.0;
      for (int i = 0; i < n; ++i) {
        const auto s = static_cast<std::size_t>(i);
        if (domain_width[s] > 0) widest = std::max(widest, (box.hi[s] - box.lo[s]) / domain_width[s]);
      }
      if (widest < 1e-4) {
        r.stopped_by = "margin not met";
        break;
      }
    }
    if (e.outcome == BoxOutcome::violates) {
      // Every point of the box is a counterexample in interval arithmetic; confirm one exactly, with
      // the FPU back in round-to-nearest (the exact types have their own floating-point filters).
      guard.reset();
      std::vector<double> mid(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i)
        mid[static_cast<std::size_t>(i)] = 0.5 * (box.lo[static_cast<std::size_t>(i)] + box.hi[static_cast<std::size_t>(i)]);
      std::optional<verify::ExactEvaluation> ev;
      if (problem.confirm(std::span<const double>(mid), ev)) {
        r.status = ProofStatus::falsified;
        r.witness = verify::exact_numbers(mid);
        r.exact = std::move(ev);
        r.stopped_by = "counterexample";
        r.coverage = decided_volume;
        r.seconds = std::chrono::duration<double>(clock::now() - t0).count();
        return r;
      }
      guard.emplace();  // not confirmed (cannot happen for a sound enclosure): keep splitting
    }
    // split along the widest coordinate relative to the domain
    int best = -1;
    double best_rel = 0.0;
    for (int i = 0; i < n; ++i) {
      const auto s = static_cast<std::size_t>(i);
      if (domain_width[s] <= 0) continue;
      const double rel = (box.hi[s] - box.lo[s]) / domain_width[s];
      if (rel > best_rel) {
        best_rel = rel;
        best = i;
      }
    }
    if (best < 0 || best_rel < opt.min_relative_width) {
      unresolved_volume += relative_volume(box);
      r.stopped_by = "resolution limit";
      continue;
    }
    const auto s = static_cast<std::size_t>(best);
    const double mid = box.lo[s] + 0.5 * (box.hi[s] - box.lo[s]);
    Box left = box, right = box;
    left.hi[s] = mid;
    right.lo[s] = mid;
    stack.push_back(right);
    stack.push_back(left);
  }
  guard.reset();
  r.coverage = std::min(1.0, decided_volume);
  if (stack.empty() && unresolved_volume == 0.0) {
    r.status = ProofStatus::proved;
    r.coverage = 1.0;
    // (unset when no point satisfies the hypotheses: the claim then holds vacuously)
    if (sup_violation > -std::numeric_limits<double>::infinity()) r.certified_margin = -sup_violation;
  }
  r.seconds = std::chrono::duration<double>(clock::now() - t0).count();
  return r;
}


ProverResult prove(const verify::Claim& claim, const ProverOptions& opt) {
  const int n = verify::claim_dimension(claim.id);
  if (n <= 0 || n > kMaxDim)
    throw std::invalid_argument("certify::prove: not a pointwise claim: " + std::string(verify::claim_name(claim.id)));
  BoxProblem problem;
  for (const auto& var : claim.variables) {
    problem.lo.push_back(var.lo);
    problem.hi.push_back(var.hi);
  }
  // The boundary claims' circle chart (verify::circle_point) branches at c = ±1.
  if (verify::claim_form(claim.id) == verify::ClaimForm::boundary) problem.cuts_of_first = {-1.0, 1.0};
  const auto k = claim.constants.cast<Interval>();
  problem.evaluate = [&claim, k](const Interval* x) { return verify::evaluate_claim(claim.id, k, claim.options, x); };
  problem.confirm = [&claim](std::span<const double> x, std::optional<verify::ExactEvaluation>& exact) {
    exact = verify::evaluate_exactly(claim, x);
    return exact->counterexample();
  };
  return prove(problem, opt);
}

}  // namespace relsafe::certify
