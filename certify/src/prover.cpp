#include "relsafe/certify/prover.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "relsafe/certify/interval.hpp"
#include "relsafe/certify/interval_dual.hpp"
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
  int node = -1;  ///< its node in the proof record (when recording)
};

enum class BoxOutcome { vacuous, holds, violates, margin_not_met, split };

struct Evaluated {
  BoxOutcome outcome = BoxOutcome::split;
  double violation_hi = 0.0;  ///< upper bound of the violation on the box (outcome holds)
  std::array<double, kMaxDim> smear{};
  bool has_smear = false;
  int hypothesis = -1;      ///< outcome vacuous: the hypothesis certainly violated
  double slack_lo = 0.0;    ///< its slack's lower bound
  bool mean_value = false;  ///< decided with the centred form
};

/// Enclosures of every hypothesis's slack (lhs − rhs) and of the violation on one box.
struct Enclosures {
  std::array<Interval, verify::ClaimValues<double>::kMaxHypotheses> slack{};
  std::array<bool, verify::ClaimValues<double>::kMaxHypotheses> by_construction{};
  int num_hypotheses = 0;
  Interval violation;
  /// Smear of each coordinate, width × |∂f/∂x| maxed over the violation and the hypotheses (0 when no
  /// gradient is known): the branch and bound splits the coordinate that widens the enclosure most.
  std::array<double, kMaxDim> smear{};
  bool has_smear = false;
};

Interval intersect(const Interval& a, const Interval& b) {
  const double lo = std::max(a.lo(), b.lo()), hi = std::min(a.hi(), b.hi());
  return lo <= hi ? Interval(lo, hi) : a;  // (both enclose the same range, so they meet)
}

/// Natural interval extension of the claim on the box. Must run under a RoundingGuard.
Enclosures natural_enclosures(const BoxProblem& problem, const Box& box, int n) {
  std::array<Interval, kMaxDim> x;
  for (int i = 0; i < n; ++i)
    x[static_cast<std::size_t>(i)] = Interval(box.lo[static_cast<std::size_t>(i)], box.hi[static_cast<std::size_t>(i)]);
  const verify::ClaimValues<Interval> v = problem.evaluate(x.data());
  Enclosures e;
  e.num_hypotheses = v.num_hypotheses;
  for (int i = 0; i < v.num_hypotheses; ++i) {
    const auto s = static_cast<std::size_t>(i);
    e.slack[s] = v.hypotheses[s].lhs - v.hypotheses[s].rhs;
    e.by_construction[s] = v.hypotheses[s].by_construction;
  }
  e.violation = v.conclusion.lhs - v.conclusion.rhs;
  return e;
}

/// Tightens `e` with the mean-value form f(m) + ∇f(X)·(X − m) (interval_dual.hpp). Under a RoundingGuard.
void centre(const BoxProblem& problem, const Box& box, int n, Enclosures& e) {
  if (!problem.evaluate_gradient) return;
  std::array<Interval, kMaxDim> mid, dx;
  std::array<detail::IntervalDual, kMaxDim> xd;
  for (int i = 0; i < n; ++i) {
    const auto s = static_cast<std::size_t>(i);
    const double m = box.lo[s] + 0.5 * (box.hi[s] - box.lo[s]);  // (lagrangian.cpp's mid_of relies on this formula)
    mid[s] = Interval(m);
    dx[s] = Interval(box.lo[s], box.hi[s]) - mid[s];
    xd[s] = detail::IntervalDual::variable(Interval(box.lo[s], box.hi[s]), i);
  }
  const verify::ClaimValues<Interval> at_mid = problem.evaluate(mid.data());
  const verify::ClaimValues<detail::IntervalDual> grad = problem.evaluate_gradient(xd.data());
  auto mean_value = [&](const Interval& f_mid, const detail::IntervalDual& lhs, const detail::IntervalDual& rhs,
                        Interval& target) {
    Interval r = f_mid;
    std::array<double, kMaxDim> sm{};
    for (int j = 0; j < n; ++j) {
      const auto s = static_cast<std::size_t>(j);
      const Interval g = lhs.d[s] - rhs.d[s];
      if (!g.is_finite()) return;  // unbounded gradient (√ at 0): keep the natural enclosure
      r += g * dx[s];
      sm[s] = std::max(std::abs(g.lo()), std::abs(g.hi())) * (box.hi[s] - box.lo[s]);
    }
    target = intersect(target, r);
    for (int j = 0; j < n; ++j)
      e.smear[static_cast<std::size_t>(j)] =
          std::max(e.smear[static_cast<std::size_t>(j)], sm[static_cast<std::size_t>(j)]);
    e.has_smear = true;
  };
  for (int i = 0; i < e.num_hypotheses; ++i) {
    const auto s = static_cast<std::size_t>(i);
    if (e.by_construction[s] || e.slack[s].hi() <= 0.0) continue;  // identities and hypotheses that hold on the box
    mean_value(at_mid.hypotheses[s].lhs - at_mid.hypotheses[s].rhs, grad.hypotheses[s].lhs, grad.hypotheses[s].rhs,
               e.slack[s]);
  }
  mean_value(at_mid.conclusion.lhs - at_mid.conclusion.rhs, grad.conclusion.lhs, grad.conclusion.rhs, e.violation);
}

Evaluated classify(const Enclosures& e, double required_margin) {
  bool all_hold = true;
  for (int i = 0; i < e.num_hypotheses; ++i) {
    const auto s = static_cast<std::size_t>(i);
    if (e.by_construction[s]) continue;  // an identity of the coordinates (e.g. |p| = 2R on the circle chart)
    if (e.slack[s].lo() > 0.0) {
      Evaluated out{BoxOutcome::vacuous, 0.0};
      out.hypothesis = i;
      out.slack_lo = e.slack[s].lo();
      return out;
    }
    if (!(e.slack[s].hi() <= 0.0)) all_hold = false;
  }
  const Interval& violation = e.violation;
  if (violation.hi() <= -required_margin) return {BoxOutcome::holds, violation.hi()};
  if (all_hold && violation.lo() > 0.0) return {BoxOutcome::violates, violation.lo()};
  if (required_margin > 0.0 && all_hold && violation.hi() <= 0.0) return {BoxOutcome::margin_not_met, violation.hi()};
  return {BoxOutcome::split, 0.0};
}

/// Decides one box: natural interval extension first, the centred form when that is not enough.
/// Must run under a RoundingGuard.
Evaluated decide(const BoxProblem& problem, const Box& box, int n, double required_margin) {
  Enclosures e = natural_enclosures(problem, box, n);
  Evaluated out = classify(e, required_margin);
  if (out.outcome != BoxOutcome::split && out.outcome != BoxOutcome::margin_not_met) return out;
  centre(problem, box, n, e);
  out = classify(e, required_margin);
  out.mean_value = true;
  out.smear = e.smear;
  out.has_smear = e.has_smear;
  return out;
}

BoxProblem claim_problem(const verify::Claim& claim) {
  BoxProblem problem;
  for (const auto& var : claim.variables) {
    problem.lo.push_back(var.lo);
    problem.hi.push_back(var.hi);
  }
  // The boundary claims' circle chart (verify::circle_point) branches at c = ±1.
  if (verify::claim_form(claim.id) == verify::ClaimForm::boundary) problem.cuts_of_first = {-1.0, 1.0};
  const auto k = claim.constants.cast<Interval>();
  problem.evaluate = [&claim, k](const Interval* x) { return verify::evaluate_claim(claim.id, k, claim.options, x); };
  const auto kd = claim.constants.cast<detail::IntervalDual>();
  problem.evaluate_gradient = [&claim, kd](const detail::IntervalDual* x) {
    return verify::evaluate_claim(claim.id, kd, claim.options, x);
  };
  problem.confirm = [&claim](std::span<const double> x, std::optional<verify::ExactEvaluation>& exact) {
    exact = verify::evaluate_exactly(claim, x);
    return exact->counterexample();
  };
  return problem;
}

}  // namespace

BoxEnclosure enclose(const verify::Claim& claim, const std::vector<double>& lo, const std::vector<double>& hi) {
  const int n = verify::claim_dimension(claim.id);
  if (n <= 0 || n > kMaxDim || static_cast<int>(lo.size()) != n || static_cast<int>(hi.size()) != n)
    throw std::invalid_argument("certify::enclose: box of the wrong dimension for " +
                                std::string(verify::claim_name(claim.id)));
  const BoxProblem problem = claim_problem(claim);
  Box box;
  for (int i = 0; i < n; ++i) {
    box.lo[static_cast<std::size_t>(i)] = lo[static_cast<std::size_t>(i)];
    box.hi[static_cast<std::size_t>(i)] = hi[static_cast<std::size_t>(i)];
  }
  Enclosures e;
  {
    RoundingGuard guard;
    e = natural_enclosures(problem, box, n);
    centre(problem, box, n, e);
  }
  BoxEnclosure out;
  for (int i = 0; i < e.num_hypotheses; ++i)
    out.hypothesis_slack.emplace_back(e.slack[static_cast<std::size_t>(i)].lo(),
                                      e.slack[static_cast<std::size_t>(i)].hi());
  out.violation = {e.violation.lo(), e.violation.hi()};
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
    int rest = 0;  // the record's node of [from, hi]: each cut splits it in two
    if (opt.record) {
      *opt.record = ProofRecord{};
      opt.record->lo = problem.lo;
      opt.record->hi = problem.hi;
      opt.record->nodes.emplace_back();
    }
    for (double c : cuts) {
      Box b = root;
      b.lo[0] = from;
      b.hi[0] = c;
      if (opt.record && c != root.hi[0]) {
        auto& nodes = opt.record->nodes;
        const int low = static_cast<int>(nodes.size()), high = low + 1;
        nodes[static_cast<std::size_t>(rest)] = {0, c, low, high, -1};
        nodes.emplace_back();
        nodes.emplace_back();
        b.node = low;
        rest = high;
      } else {
        b.node = rest;
      }
      pieces.push_back(b);
      from = c;
    }
    for (auto it = pieces.rbegin(); it != pieces.rend(); ++it) stack.push_back(*it);
  }
  double decided_volume = 0.0, unresolved_volume = 0.0;
  double sup_violation = -std::numeric_limits<double>::infinity();
  r.stopped_by = "complete";
  // Only a pass that decided every box proves the claim and sets the margin: a stop ("margin not met",
  // a budget) leaves the box it stopped at, and any boxes still stacked, undecided.
  bool stopped_early = false;
  double required_margin = opt.required_margin;
  long box_limit = opt.max_boxes;
  // Goes on at margin 0 with a fresh budget (ProverOptions::fall_back_to_zero_margin); false when it cannot.
  auto fall_back = [&] {
    if (!opt.fall_back_to_zero_margin || r.fell_back || !(required_margin > 0.0)) return false;
    r.fell_back = true;
    required_margin = 0.0;
    box_limit = r.boxes + opt.max_boxes;
    return true;
  };
  std::optional<RoundingGuard> guard(std::in_place);
  while (!stack.empty()) {
    if (r.boxes >= box_limit && !fall_back()) {
      r.stopped_by = "box budget";
      stopped_early = true;
      break;
    }
    if (opt.max_seconds > 0 && (r.boxes & 1023) == 0 &&
        std::chrono::duration<double>(clock::now() - t0).count() > opt.max_seconds) {
      r.stopped_by = "time budget";
      stopped_early = true;
      break;
    }
    const Box box = stack.back();
    stack.pop_back();
    ++r.boxes;
    Evaluated e;
    try {
      e = decide(problem, box, n, required_margin);
    } catch (const UndecidedBranch&) {
      ++r.undecided_branches;
      e.outcome = BoxOutcome::split;
    }
    if (opt.record && (e.outcome == BoxOutcome::vacuous || e.outcome == BoxOutcome::holds)) {
      ProofLeaf leaf{
          box.node, e.hypothesis, e.mean_value, e.outcome == BoxOutcome::vacuous ? e.slack_lo : e.violation_hi, {}};
      if (problem.multiplier) leaf.lambda = problem.multiplier();
      opt.record->nodes[static_cast<std::size_t>(box.node)].leaf = static_cast<int>(opt.record->leaves.size());
      opt.record->leaves.push_back(leaf);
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
      // In a pass that falls back, a box with a known attained violation (BoxProblem::attained_violation)
      // falls back only on a point that attains less than the margin, else is split on, down to 10⁻⁷.
      bool out_of_reach = widest < 1e-7 || !opt.fall_back_to_zero_margin || !problem.attained_violation;
      if (widest < 1e-4 && !out_of_reach) {
        std::array<double, kMaxDim> mid{};
        for (int i = 0; i < n; ++i) {
          const auto s = static_cast<std::size_t>(i);
          mid[s] = box.lo[s] + 0.5 * (box.hi[s] - box.lo[s]);
        }
        out_of_reach = problem.attained_violation(mid.data()) > -required_margin;
      }
      if (widest < 1e-4 && out_of_reach && fall_back()) {
        stack.push_back(box);  // decided again at margin 0
        continue;
      }
      if (widest < 1e-4 && out_of_reach) {
        r.stopped_by = "margin not met";
        stopped_early = true;
        break;
      }
    }
    if (e.outcome == BoxOutcome::violates && problem.can_falsify) {
      // Every point of the box is a counterexample in interval arithmetic; confirm one exactly, with
      // the FPU back in round-to-nearest (the exact types have their own floating-point filters).
      guard.reset();
      std::vector<double> mid(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i)
        mid[static_cast<std::size_t>(i)] =
            0.5 * (box.lo[static_cast<std::size_t>(i)] + box.hi[static_cast<std::size_t>(i)]);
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
    // split the coordinate of largest smear (width × |gradient|), or the widest one relative to the domain
    int best = -1;
    double best_rel = 0.0, widest_rel = 0.0, best_smear = 0.0;
    for (int i = 0; i < n; ++i) {
      const auto s = static_cast<std::size_t>(i);
      if (domain_width[s] <= 0) continue;
      const double rel = (box.hi[s] - box.lo[s]) / domain_width[s];
      widest_rel = std::max(widest_rel, rel);
      if (rel < opt.min_relative_width) continue;
      if (!problem.split_scale.empty()) {
        const double scaled = (box.hi[s] - box.lo[s]) * problem.split_scale[s];
        if (scaled > best_smear) {
          best_smear = scaled;
          best = i;
          best_rel = rel;
        }
      } else if (e.has_smear) {
        if (e.smear[s] > best_smear) {
          best_smear = e.smear[s];
          best = i;
          best_rel = rel;
        }
      } else if (rel > best_rel) {
        best_rel = rel;
        best = i;
      }
    }
    if (best < 0 && widest_rel >= opt.min_relative_width) {  // no informative smear: widest coordinate
      for (int i = 0; i < n; ++i) {
        const auto s = static_cast<std::size_t>(i);
        if (domain_width[s] > 0 && (box.hi[s] - box.lo[s]) / domain_width[s] == widest_rel) best = i;
      }
      best_rel = widest_rel;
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
    if (opt.record) {
      auto& nodes = opt.record->nodes;
      left.node = static_cast<int>(nodes.size());
      right.node = left.node + 1;
      nodes[static_cast<std::size_t>(box.node)] = {best, mid, left.node, right.node, -1};
      nodes.emplace_back();
      nodes.emplace_back();
    }
    stack.push_back(right);
    stack.push_back(left);
  }
  guard.reset();
  r.required_margin = required_margin;
  r.coverage = std::min(1.0, decided_volume);
  if (!stopped_early && stack.empty() && unresolved_volume == 0.0) {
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
  return prove(claim_problem(claim), opt);
}

}  // namespace relsafe::certify
