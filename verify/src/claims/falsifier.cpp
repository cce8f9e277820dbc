#include "relsafe/verify/falsifier.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>
#include <thread>
#include <utility>
#include <cstdlib>
#include <fmt/format.h>

#include "dual.hpp"
#include "ipopt_refine.hpp"
#include "relsafe/core/random.hpp"

namespace relsafe::verify {

std::string_view verdict_name(Verdict v) { return v == Verdict::falsified ? "falsified" : "no_violation_found"; }

std::uint64_t claim_seed(std::uint64_t seed, ClaimId id, int robot) {
  const auto ids = all_claim_ids();
  const auto k = static_cast<std::uint64_t>(std::find(ids.begin(), ids.end(), id) - ids.begin());
  return run_seed(seed, 2 * k + static_cast<std::uint64_t>(robot - 1));
}

namespace {

constexpr int kN = 7;  // largest claim dimension (the `.sampled` claims)
using D1 = detail::Dual<kN>;
using D2 = detail::Dual2<kN>;
constexpr int kMaxH = ClaimValues<double>::kMaxHypotheses;
constexpr std::size_t kPoolSize = 16;

/// A point the search has seen whose hypotheses hold in double (up to a relative 1e-12).
struct Candidate {
  std::vector<double> x;
  double violation = 0.0;
  std::string found_by;
};

/// One search over one claim: evaluation with exact derivatives, counting, budget, candidate pool.
/// Optimizers see the free coordinates only (all of them, unless some are fixed by the caller).
class Problem {
 public:
  Problem(const Claim& claim, long budget, const Deadline& deadline)
      : claim_(claim), n_(claim_dimension(claim.id)), budget_(budget), deadline_(deadline) {
    for (const auto& v : claim.variables) {
      lo_.push_back(v.lo);
      hi_.push_back(v.hi);
    }
    fixed_.assign(static_cast<std::size_t>(n_), false);
    base_.assign(static_cast<std::size_t>(n_), 0.0);
    for (int i = 0; i < n_; ++i)
      base_[static_cast<std::size_t>(i)] = 0.5 * (lo_[static_cast<std::size_t>(i)] + hi_[static_cast<std::size_t>(i)]);
    for (int i = 0; i < n_; ++i)
      if (lo_[static_cast<std::size_t>(i)] == hi_[static_cast<std::size_t>(i)])
        fixed_[static_cast<std::size_t>(i)] = true;
    for (std::size_t i = 0; i < claim.hypotheses.size(); ++i)
      if (!claim.hypotheses[i].by_construction) searched_.push_back(static_cast<int>(i));
    margin_.assign(searched_.size(), 0.0);
    k1_ = claim.constants.cast<D1>();
    k2_ = claim.constants.cast<D2>();
    rebuild_free();
  }

  void fix(std::span<const bool> fixed, std::span<const double> values) {
    for (int i = 0; i < n_; ++i)
      if (fixed[static_cast<std::size_t>(i)]) {
        fixed_[static_cast<std::size_t>(i)] = true;
        base_[static_cast<std::size_t>(i)] = values[static_cast<std::size_t>(i)];
      }
    rebuild_free();
    last_xg_.clear();
  }
  /// Tightens hypothesis i to lhs − rhs + margin_i ≤ 0 with margin_i = τ(1 + |lhs| + |rhs|) at x.
  void tighten(double tau, std::span<const double> x) {
    const ClaimValues<double> v = evaluate(claim_, x);
    for (std::size_t j = 0; j < searched_.size(); ++j) {
      const auto& s = v.hypotheses[static_cast<std::size_t>(searched_[j])];
      margin_[j] = tau * (1.0 + std::abs(s.lhs) + std::abs(s.rhs));
    }
  }

  int free_dim() const { return static_cast<int>(free_.size()); }
  int num_constraints() const { return static_cast<int>(searched_.size()); }
  std::vector<double> free_lo() const { return gather(lo_); }
  std::vector<double> free_hi() const { return gather(hi_); }
  std::vector<double> free_of(std::span<const double> full) const { return gather(full); }
  std::vector<double> full_of(const double* xf) const {
    std::vector<double> x = base_;
    for (std::size_t j = 0; j < free_.size(); ++j) x[static_cast<std::size_t>(free_[j])] = xf[j];
    return x;
  }
  std::vector<double> center_free() const {
    std::vector<double> c;
    for (int i : free_) c.push_back(0.5 * (lo_[static_cast<std::size_t>(i)] + hi_[static_cast<std::size_t>(i)]));
    return c;
  }

  long evaluations() const { return evals_; }
  long budget() const { return budget_; }
  bool exhausted() const { return evals_ >= budget_ || timed_out_; }
  /// The deadline passed during the search.
  bool timed_out() const { return timed_out_; }
  const Deadline& deadline() const { return deadline_; }
  void set_budget(long b) { budget_ = b; }
  void set_strategy(const char* s) { strategy_ = s; }
  const std::vector<Candidate>& pool() const { return pool_; }

  // ---- evaluations (each counts one) ----
  ClaimValues<double> values(const std::vector<double>& x) {
    count();
    ClaimValues<double> v = evaluate(claim_, x);
    observe(x, v);
    return v;
  }
  /// Violation and constraints with gradients with respect to the free coordinates.
  ClaimValues<D1> gradients(const std::vector<double>& x) {
    // NLopt asks for the objective and the constraints at the same point one after the other.
    if (x == last_xg_) return last_vg_;
    count();
    std::array<D1, kN> xs{};
    int j = 0;
    for (int i = 0; i < n_; ++i)
      xs[static_cast<std::size_t>(i)] = fixed_[static_cast<std::size_t>(i)]
                                            ? D1(x[static_cast<std::size_t>(i)])
                                            : D1::variable(x[static_cast<std::size_t>(i)], j++);
    ClaimValues<D1> v = evaluate_claim<D1>(claim_.id, k1_, claim_.options, xs.data());
    observe(x, plain(v));
    last_xg_ = x;
    last_vg_ = v;
    return v;
  }
  ClaimValues<D2> hessians(const std::vector<double>& x) {
    count();
    std::array<D2, kN> xs{};
    int j = 0;
    for (int i = 0; i < n_; ++i)
      xs[static_cast<std::size_t>(i)] = fixed_[static_cast<std::size_t>(i)]
                                            ? D2(x[static_cast<std::size_t>(i)])
                                            : D2::variable(x[static_cast<std::size_t>(i)], j++);
    return evaluate_claim<D2>(claim_.id, k2_, claim_.options, xs.data());
  }

  // ---- NLopt callbacks on free coordinates ----
  static double violation_cb(unsigned, const double* xf, double* grad, void* self) {
    auto& P = *static_cast<Problem*>(self);
    const std::vector<double> x = P.full_of(xf);
    if (!grad) return P.values(x).violation();
    const ClaimValues<D1> v = P.gradients(x);
    const D1 viol = v.violation();
    for (int j = 0; j < P.free_dim(); ++j) grad[j] = viol.d(j);
    return viol.v;
  }
  static void hypotheses_cb(unsigned m, double* result, unsigned, const double* xf, double* grad, void* self) {
    auto& P = *static_cast<Problem*>(self);
    const std::vector<double> x = P.full_of(xf);
    if (!grad) {
      const ClaimValues<double> v = P.cached_or_values(x);
      for (unsigned k = 0; k < m; ++k) {
        const auto& s = v.hypotheses[static_cast<std::size_t>(P.searched_[k])];
        result[k] = s.lhs - s.rhs + P.margin_[k] + rounding_allowance(s.lhs, s.rhs);
      }
      return;
    }
    const ClaimValues<D1> v = P.gradients(x);
    const int nf = P.free_dim();
    for (unsigned k = 0; k < m; ++k) {
      const auto& s = v.hypotheses[static_cast<std::size_t>(P.searched_[k])];
      const D1 g = s.lhs - s.rhs;
      result[k] = g.v + P.margin_[k] + rounding_allowance(s.lhs.v, s.rhs.v);
      for (int j = 0; j < nf; ++j) grad[k * static_cast<unsigned>(nf) + static_cast<unsigned>(j)] = g.d(j);
    }
  }
  /// violation − μ Σ max(0, g_i)²: the merit the bound-constrained global methods maximize.
  static double merit_cb(unsigned, const double* xf, double* grad, void* self) {
    auto& P = *static_cast<Problem*>(self);
    const std::vector<double> x = P.full_of(xf);
    constexpr double mu = 1e3;
    if (!grad) {
      const ClaimValues<double> v = P.values(x);
      double pen = 0.0;
      for (int i : P.searched_) {
        const double g = v.hypotheses[static_cast<std::size_t>(i)].lhs - v.hypotheses[static_cast<std::size_t>(i)].rhs;
        if (g > 0.0) pen += g * g;
      }
      return v.violation() - mu * pen;
    }
    const ClaimValues<D1> v = P.gradients(x);
    D1 m = v.violation();
    for (int i : P.searched_) {
      const D1 g = v.hypotheses[static_cast<std::size_t>(i)].lhs - v.hypotheses[static_cast<std::size_t>(i)].rhs;
      if (g.v > 0.0) m -= D1(mu) * g * g;
    }
    for (int j = 0; j < P.free_dim(); ++j) grad[j] = m.d(j);
    return m.v;
  }

  /// The optimizers see every hypothesis shifted inwards by a few rounding errors of its sides, so
  /// their points usually satisfy it exactly too; 1e-13 relative moves the worst case negligibly.
  static double rounding_allowance(double lhs, double rhs) { return 1e-13 * (1.0 + std::abs(lhs) + std::abs(rhs)); }

  /// −Σ max(0, g_i + margin_i)²: maximized (to 0) to restore feasibility.
  static double penalty_cb(unsigned, const double* xf, double* grad, void* self) {
    auto& P = *static_cast<Problem*>(self);
    const std::vector<double> x = P.full_of(xf);
    const ClaimValues<D1> v = P.gradients(x);
    D1 pen(0.0);
    for (std::size_t k = 0; k < P.searched_.size(); ++k) {
      const auto& s = v.hypotheses[static_cast<std::size_t>(P.searched_[k])];
      const D1 g = s.lhs - s.rhs + D1(P.margin_[k] + rounding_allowance(s.lhs.v, s.rhs.v));
      if (g.v > 0.0) pen += g * g;
    }
    if (grad)
      for (int j = 0; j < P.free_dim(); ++j) grad[j] = -pen.d(j);
    return -pen.v;
  }
  /// The (tightened) hypotheses hold in double at the free coordinates xf.
  bool feasible_free(const std::vector<double>& xf) {
    const std::vector<double> x = full_of(xf.data());
    ++evals_;  // counted, but never stops the caller (it is not inside an optimizer)
    const ClaimValues<double> v = evaluate(claim_, x);
    observe(x, v);
    for (std::size_t k = 0; k < searched_.size(); ++k) {
      const auto& s = v.hypotheses[static_cast<std::size_t>(searched_[k])];
      if (!(s.lhs - s.rhs + margin_[k] + rounding_allowance(s.lhs, s.rhs) <= 0.0)) return false;
    }
    return std::isfinite(v.violation());
  }

  /// Whether x satisfies the hypotheses in double (candidates for the exact re-check).
  static bool nearly_feasible(const ClaimValues<double>& v, const std::vector<int>& searched) {
    for (int i : searched) {
      const auto& s = v.hypotheses[static_cast<std::size_t>(i)];
      if (!(s.lhs - s.rhs <= 0.0)) return false;
    }
    return std::isfinite(v.violation());
  }
  const std::vector<int>& searched() const { return searched_; }
  const Claim& claim() const { return claim_; }

 private:
  template <class T>
  static ClaimValues<double> plain(const ClaimValues<T>& v) {
    ClaimValues<double> out;
    out.num_hypotheses = v.num_hypotheses;
    for (int i = 0; i < v.num_hypotheses; ++i) {
      const auto& s = v.hypotheses[static_cast<std::size_t>(i)];
      out.hypotheses[static_cast<std::size_t>(i)] = {s.name, s.by_construction, s.lhs.v, s.rhs.v};
    }
    out.conclusion = {v.conclusion.name, false, v.conclusion.lhs.v, v.conclusion.rhs.v};
    return out;
  }
  std::vector<double> gather(std::span<const double> full) const {
    std::vector<double> out;
    for (int i : free_) out.push_back(full[static_cast<std::size_t>(i)]);
    return out;
  }
  void rebuild_free() {
    free_.clear();
    for (int i = 0; i < n_; ++i)
      if (!fixed_[static_cast<std::size_t>(i)]) free_.push_back(i);
  }
  void count() {
    if (evals_ >= budget_ || timed_out_) throw nlopt::forced_stop();
    if ((evals_ & 63) == 0 && deadline_.passed()) {  // the clock, every 64 evaluations
      timed_out_ = true;
      throw nlopt::forced_stop();
    }
    ++evals_;
  }
  ClaimValues<double> cached_or_values(const std::vector<double>& x) {
    if (x == last_x_) return last_v_;
    return values(x);
  }
  void observe(const std::vector<double>& x, const ClaimValues<double>& v) {
    last_x_ = x;
    last_v_ = v;
    if (!nearly_feasible(v, searched_)) return;
    const double viol = v.violation();
    // De-duplicate: a point within 1e-9 of the interval widths of a pool entry replaces it if better.
    for (auto& c : pool_) {
      bool same = true;
      for (int i = 0; i < n_ && same; ++i) {
        const double w = std::max(hi_[static_cast<std::size_t>(i)] - lo_[static_cast<std::size_t>(i)], 1e-300);
        same = std::abs(c.x[static_cast<std::size_t>(i)] - x[static_cast<std::size_t>(i)]) <= 1e-9 * w;
      }
      if (same) {
        if (viol > c.violation) c = {x, viol, strategy_};
        sort_pool();
        return;
      }
    }
    if (pool_.size() < kPoolSize || viol > pool_.back().violation) {
      if (pool_.size() == kPoolSize) pool_.pop_back();
      pool_.push_back({x, viol, strategy_});
      sort_pool();
    }
  }
  void sort_pool() {
    std::stable_sort(pool_.begin(), pool_.end(),
                     [](const Candidate& a, const Candidate& b) { return a.violation > b.violation; });
  }

  const Claim& claim_;
  int n_;
  long budget_;
  Deadline deadline_;
  bool timed_out_ = false;
  long evals_ = 0;
  std::vector<double> lo_, hi_, base_;
  std::vector<bool> fixed_;
  std::vector<int> free_;
  std::vector<int> searched_;  ///< hypotheses the optimizers see (not the by-construction ones)
  std::vector<double> margin_;
  ClaimConstants<D1> k1_;
  ClaimConstants<D2> k2_;
  std::vector<Candidate> pool_;
  std::vector<double> last_x_, last_xg_;
  ClaimValues<double> last_v_;
  ClaimValues<D1> last_vg_;
  const char* strategy_ = "";
};

void clamp_into(std::vector<double>& x, const std::vector<double>& lo, const std::vector<double>& hi) {
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::clamp(x[i], lo[i], hi[i]);
}

/// Runs an NLopt optimizer; budget exhaustion and roundoff stops are normal ends. Returns the final x.
std::vector<double> run(nlopt::opt& o, std::vector<double> x) {
  double f = 0.0;
  try {
    o.optimize(x, f);
  } catch (const std::exception&) {
    // forced_stop (budget), roundoff_limited, or a failed local step: the pool keeps what was seen.
  }
  return x;
}

void bounds(nlopt::opt& o, const Problem& P) {
  o.set_lower_bounds(P.free_lo());
  o.set_upper_bounds(P.free_hi());
}

long remaining(const Problem& P, long cap) { return std::max(0L, std::min(cap, P.budget() - P.evaluations())); }

std::vector<double> slsqp(Problem& P, std::vector<double> xf, long maxeval) {
  if (P.free_dim() == 0 || maxeval < 2) return xf;
  nlopt::opt o(nlopt::LD_SLSQP, static_cast<unsigned>(P.free_dim()));
  bounds(o, P);
  o.set_max_objective(&Problem::violation_cb, &P);
  if (P.num_constraints() > 0)
    o.add_inequality_mconstraint(&Problem::hypotheses_cb, &P,
                                 std::vector<double>(static_cast<std::size_t>(P.num_constraints()), 0.0));
  o.set_xtol_rel(1e-14);  // NLopt's SLSQP stops early on an absolute f tolerance: none is set
  o.set_maxeval(static_cast<int>(maxeval));
  clamp_into(xf, P.free_lo(), P.free_hi());
  return run(o, xf);
}

/// A local search that tolerates infeasible starts: feasibility first (L-BFGS on the squared
/// constraint violation, stopping at 0), then SLSQP on the violation, and CCSA (MMA, which keeps
/// its outer iterates feasible) from the feasible point if SLSQP ends outside the hypotheses.
std::vector<double> local_search(Problem& P, std::vector<double> xf, long maxeval) {
  if (P.free_dim() == 0 || maxeval < 10 || P.timed_out()) return xf;
  const auto n = static_cast<unsigned>(P.free_dim());
  clamp_into(xf, P.free_lo(), P.free_hi());
  const long start = P.evaluations();
  auto left = [&] { return std::max(0L, maxeval - (P.evaluations() - start)); };
  if (!P.feasible_free(xf) && P.num_constraints() > 0) {
    nlopt::opt o(nlopt::LD_LBFGS, n);
    bounds(o, P);
    o.set_max_objective(&Problem::penalty_cb, &P);
    o.set_stopval(0.0);
    o.set_xtol_rel(1e-14);
    o.set_maxeval(static_cast<int>(std::max(2L, std::min(100L, left() / 3))));
    xf = run(o, xf);
  }
  const std::vector<double> start_point = xf;
  const bool start_feasible = P.feasible_free(start_point);
  xf = slsqp(P, xf, left());
  if (left() > 10 && start_feasible && !P.feasible_free(xf)) {
    nlopt::opt o(nlopt::LD_MMA, n);
    bounds(o, P);
    o.set_max_objective(&Problem::violation_cb, &P);
    o.add_inequality_mconstraint(&Problem::hypotheses_cb, &P,
                                 std::vector<double>(static_cast<std::size_t>(P.num_constraints()), 0.0));
    o.set_xtol_rel(1e-12);
    o.set_maxeval(static_cast<int>(left()));
    xf = run(o, start_point);
  }
  return xf;
}

std::vector<double> direct_l(Problem& P, long maxeval) {
  nlopt::opt o(nlopt::GN_DIRECT_L, static_cast<unsigned>(P.free_dim()));
  bounds(o, P);
  o.set_max_objective(&Problem::merit_cb, &P);
  o.set_maxeval(static_cast<int>(maxeval));
  return run(o, P.center_free());
}

std::vector<double> isres(Problem& P, long maxeval, std::uint64_t seed) {
  nlopt::opt o(nlopt::GN_ISRES, static_cast<unsigned>(P.free_dim()));
  bounds(o, P);
  o.set_max_objective(&Problem::violation_cb, &P);
  if (P.num_constraints() > 0)
    o.add_inequality_mconstraint(&Problem::hypotheses_cb, &P,
                                 std::vector<double>(static_cast<std::size_t>(P.num_constraints()), 0.0));
  o.set_maxeval(static_cast<int>(maxeval));
  nlopt::srand(static_cast<unsigned long>(seed));  // NLopt's generator is thread-local
  return run(o, P.center_free());
}

std::vector<double> mlsl(Problem& P, long maxeval, std::uint64_t seed) {
  const auto n = static_cast<unsigned>(P.free_dim());
  nlopt::opt o(nlopt::G_MLSL_LDS, n);
  nlopt::opt local(nlopt::LD_LBFGS, n);
  local.set_xtol_rel(1e-10);
  local.set_ftol_abs(1e-14);
  local.set_maxeval(100);
  o.set_local_optimizer(local);
  bounds(o, P);
  o.set_max_objective(&Problem::merit_cb, &P);
  o.set_maxeval(static_cast<int>(maxeval));
  nlopt::srand(static_cast<unsigned long>(seed));
  return run(o, P.center_free());
}

/// Ipopt with exact first and second derivatives, from a candidate. Every point it evaluates enters
/// the pool; its callbacks report the budget's end as an evaluation error (never an exception).
void ipopt_refine(Problem& P, const std::vector<double>& x_full) {
  const int n = P.free_dim(), m = P.num_constraints();
  if (n == 0) return;
  detail::SmoothProblem sp;
  sp.n = n;
  sp.m = m;
  sp.lo = P.free_lo();
  sp.hi = P.free_hi();
  const auto& searched = P.searched();
  sp.values = [&P, &searched, m](const double* xf, double& f, double* g) {
    if (P.exhausted()) return false;
    const ClaimValues<double> v = P.values(P.full_of(xf));
    f = v.violation();
    for (int k = 0; k < m; ++k) {
      const auto& s = v.hypotheses[static_cast<std::size_t>(searched[static_cast<std::size_t>(k)])];
      g[k] = s.lhs - s.rhs + Problem::rounding_allowance(s.lhs, s.rhs);
    }
    return std::isfinite(f);
  };
  sp.first = [&P, &searched, n, m](const double* xf, double* grad_f, double* jac) {
    if (P.exhausted()) return false;
    const ClaimValues<D1> v = P.gradients(P.full_of(xf));
    const D1 viol = v.violation();
    for (int j = 0; j < n; ++j) grad_f[j] = viol.d(j);
    for (int k = 0; k < m; ++k) {
      const auto& s = v.hypotheses[static_cast<std::size_t>(searched[static_cast<std::size_t>(k)])];
      const D1 g = s.lhs - s.rhs;
      for (int j = 0; j < n; ++j) jac[k * n + j] = g.d(j);
    }
    return true;
  };
  sp.second = [&P, &searched, n, m](const double* xf, double sigma, const double* lambda, double* hess) {
    if (P.exhausted()) return false;
    const ClaimValues<D2> v = P.hessians(P.full_of(xf));
    Eigen::Matrix<double, kN, kN> H = -sigma * v.violation().H;
    for (int k = 0; k < m; ++k) {
      const auto& s = v.hypotheses[static_cast<std::size_t>(searched[static_cast<std::size_t>(k)])];
      H += lambda[k] * (s.lhs - s.rhs).H;
    }
    int idx = 0;
    for (int r = 0; r < n; ++r)
      for (int c = 0; c <= r; ++c) hess[idx++] = H(r, c);
    return true;
  };
  detail::refine_with_ipopt(sp, P.free_of(x_full), 100,
                            P.deadline().set() ? std::max(1e-3, P.deadline().remaining()) : 0.0);
}

/// Uniform point of the free box.
std::vector<double> random_start(const Problem& P, Rng& rng) {
  const auto lo = P.free_lo(), hi = P.free_hi();
  std::vector<double> x(lo.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = rng.uniform(lo[i], hi[i]);
  return x;
}

struct ExactOutcome {
  std::optional<ExactEvaluation> counterexample;
  std::vector<double> counterexample_x;
  std::string found_by;
  std::optional<ExactEvaluation> best_feasible;  ///< largest exact violation among exactly feasible points
  std::vector<double> best_feasible_x;
  long checks = 0;
  std::vector<std::vector<double>> checked;  ///< points already re-checked
};

void exact_check(const Claim& claim, const std::vector<double>& x, const std::string& by, ExactOutcome& out) {
  if (std::find(out.checked.begin(), out.checked.end(), x) != out.checked.end()) return;
  out.checked.push_back(x);
  ExactEvaluation ev = evaluate_exactly(claim, x);
  ++out.checks;
  if (ev.hypotheses_hold && (!out.best_feasible || ev.violation > out.best_feasible->violation)) {
    out.best_feasible = ev;
    out.best_feasible_x = x;
  }
  if (ev.counterexample() && (!out.counterexample || ev.violation > out.counterexample->violation)) {
    out.counterexample = std::move(ev);
    out.counterexample_x = x;
    out.found_by = by;
  }
}

/// Exact re-check of the pool, best first; a candidate whose hypotheses fail only by rounding is
/// moved inside by SLSQP with constraints tightened by τ = 1e-12, 1e-9, 1e-6 and checked again.
void exact_phase(Problem& P, ExactOutcome& out, bool stop_at_first) {
  const std::vector<Candidate> pool = P.pool();
  int rescued = 0;
  for (const Candidate& c : pool) {
    if (out.counterexample && (stop_at_first || c.violation <= out.counterexample->violation)) break;
    if (std::find(out.checked.begin(), out.checked.end(), c.x) != out.checked.end()) continue;
    exact_check(P.claim(), c.x, c.found_by, out);
    const bool passed = out.counterexample && out.counterexample_x == c.x;
    if (passed || !(c.violation > 0.0) || rescued >= 4) continue;
    ++rescued;
    for (double tau : {1e-12, 1e-9, 1e-6}) {
      if (P.exhausted()) break;
      P.tighten(tau, c.x);
      P.set_strategy("slsqp-tightened");
      const std::vector<double> xf = local_search(P, P.free_of(c.x), remaining(P, 300));
      P.tighten(0.0, c.x);
      const std::vector<double> x = P.full_of(xf.data());
      exact_check(P.claim(), x, std::string(c.found_by) + "+tightened", out);
      if (out.counterexample && out.counterexample_x == x) break;
    }
  }
}

LipschitzEstimate estimate_lipschitz(const Claim& claim, long budget, std::uint64_t seed, long& evaluations,
                                     long& exact_checks, const Deadline& deadline, bool& timed_out) {
  LipschitzEstimate est;
  Claim unit = claim;  // γ_h = 1: the conclusion's right-hand side is ‖p − q‖ or ‖p − q‖²
  unit.constants.condition.gamma_h = 1.0;
  Rng rng(seed);
  const double rho = claim.constants.rho_max;
  const int levels = 4;
  std::vector<double> prev_x;
  const long per_level = std::max(200L, budget / levels);
  struct Ctx {
    const Claim* c;
    double delta2;
    long evals;
    long cap;
    const Deadline* deadline;
    bool timed_out;
  };
  for (int lev = 0; lev < levels; ++lev) {
    const double delta = rho * std::pow(10.0, -(lev + 1));
    Ctx ctx{&unit, delta * delta, 0, per_level, &deadline, timed_out};
    auto ratio_cb = [](unsigned, const double* x, double* grad, void* d) -> double {
      auto& C = *static_cast<Ctx*>(d);
      if (C.evals >= C.cap || C.timed_out) throw nlopt::forced_stop();
      if ((C.evals & 63) == 0 && C.deadline->passed()) {
        C.timed_out = true;
        throw nlopt::forced_stop();
      }
      ++C.evals;
      std::array<D1, kN> xs{};
      for (int i = 0; i < 4; ++i) xs[static_cast<std::size_t>(i)] = D1::variable(x[i], i);
      const ClaimValues<D1> v = evaluate_claim<D1>(C.c->id, C.c->constants.cast<D1>(), C.c->options, xs.data());
      const D1 r = v.conclusion.lhs / v.conclusion.rhs;
      if (grad)
        for (int i = 0; i < 4; ++i) grad[i] = std::isfinite(r.d(i)) ? r.d(i) : 0.0;
      return std::isfinite(r.v) ? r.v : 0.0;
    };
    auto cons_cb = [](unsigned m, double* res, unsigned, const double* x, double* grad, void* d) {
      auto& C = *static_cast<Ctx*>(d);
      std::array<D1, kN> xs{};
      for (int i = 0; i < 4; ++i) xs[static_cast<std::size_t>(i)] = D1::variable(x[i], i);
      const ClaimValues<D1> v = evaluate_claim<D1>(C.c->id, C.c->constants.cast<D1>(), C.c->options, xs.data());
      const D1 dx = xs[0] - xs[2], dy = xs[1] - xs[3];
      const std::array<D1, 3> g{v.hypotheses[0].lhs - v.hypotheses[0].rhs, v.hypotheses[1].lhs - v.hypotheses[1].rhs,
                                D1(C.delta2) - (dx * dx + dy * dy)};  // ‖p − q‖ ≥ δ
      for (unsigned k = 0; k < m; ++k) {
        res[k] = g[k].v;
        if (grad)
          for (int i = 0; i < 4; ++i) grad[k * 4 + static_cast<unsigned>(i)] = g[k].d(i);
      }
    };
    double best = -1.0;
    std::vector<double> best_x;
    // Continuation: the previous level's witness with q moved to the new separation is the first start.
    std::vector<double> carried;
    if (!prev_x.empty()) {
      carried = prev_x;
      const double scale = delta / std::max(1e-300, std::hypot(prev_x[2] - prev_x[0], prev_x[3] - prev_x[1]));
      carried[2] = prev_x[0] + scale * (prev_x[2] - prev_x[0]);
      carried[3] = prev_x[1] + scale * (prev_x[3] - prev_x[1]);
    }
    while (ctx.evals + 50 < ctx.cap && !ctx.timed_out) {
      nlopt::opt o(nlopt::LD_SLSQP, 4);
      o.set_lower_bounds(std::vector<double>(4, -rho));
      o.set_upper_bounds(std::vector<double>(4, rho));
      o.set_max_objective(+ratio_cb, &ctx);
      o.add_inequality_mconstraint(+cons_cb, &ctx, std::vector<double>(3, 0.0));
      o.set_xtol_rel(1e-12);
      o.set_maxeval(200);
      // Starts on the separation constraint, where the ratio is largest: p uniform in D, q = p ± δu.
      const double rp = rho * std::sqrt(rng.uniform01()), tp = rng.uniform(-std::numbers::pi, std::numbers::pi);
      const double tu = rng.uniform(-std::numbers::pi, std::numbers::pi);
      std::vector<double> x{rp * std::cos(tp), rp * std::sin(tp), 0.0, 0.0};
      const double sign = std::hypot(x[0] + delta * std::cos(tu), x[1] + delta * std::sin(tu)) <= rho ? 1.0 : -1.0;
      x[2] = x[0] + sign * delta * std::cos(tu);
      x[3] = x[1] + sign * delta * std::sin(tu);
      if (!carried.empty()) x = std::exchange(carried, {});
      x = run(o, x);
      const ClaimValues<double> v = evaluate(unit, x);
      const double dx = x[0] - x[2], dy = x[1] - x[3];
      const bool ok = v.hypotheses[0].lhs <= v.hypotheses[0].rhs && v.hypotheses[1].lhs <= v.hypotheses[1].rhs &&
                      dx * dx + dy * dy >= 0.999 * ctx.delta2;
      const double r = v.conclusion.lhs / v.conclusion.rhs;
      if (ok && std::isfinite(r) && r > best) {
        best = r;
        best_x = x;
      }
    }
    evaluations += ctx.evals;
    timed_out = ctx.timed_out;
    if (best_x.empty()) continue;
    prev_x = best_x;
    // The ratio at the witness from the exact values of both sides (a valid γ_h is at least this);
    // if rounding put a point just outside D, shrink both towards the origin.
    ExactEvaluation ev = evaluate_exactly(unit, best_x);
    ++exact_checks;
    for (int shrink = 1; !ev.hypotheses_hold && shrink <= 4; ++shrink) {
      std::vector<double> xs = best_x;
      for (auto& xi : xs) xi *= 1.0 - std::ldexp(1.0, -52 + 4 * shrink);
      ev = evaluate_exactly(unit, xs);
      ++exact_checks;
    }
    if (!ev.hypotheses_hold) continue;
    est.separations.push_back(delta);
    est.ratios.push_back(ev.conclusion.lhs_approx / ev.conclusion.rhs_approx);
  }
  if (!est.ratios.empty()) est.tightest = est.ratios.back();
  const std::size_t k = est.ratios.size();
  // Ratio ~ 1/δ: it grows by ≥ 5× per decade over the last two decades.
  est.grows_without_bound =
      k >= 3 && est.ratios[k - 1] >= 5.0 * est.ratios[k - 2] && est.ratios[k - 2] >= 5.0 * est.ratios[k - 3];
  return est;
}

ClaimResult falsify_markov(const Claim& claim, const FalsifierOptions& opt) {
  ClaimResult r;
  r.id = claim.id;
  r.robot = claim.robot;
  const ConditionParams<double>& c = claim.constants.condition;
  const MarkovReport rep = analyze_markov_step(c, opt.covariance);
  r.markov = rep;
  r.evaluations = 1;
  r.max_violation = rep.worst_case.sup - rep.eta_half;  // P(Γ₁ > z*) − η/2 in the worst case
  r.found_by = "closed form (Markov / Cantelli moment bounds)";
  // The extremal law exactly: two points {a, b}, b just above r_threshold (the strict '>' of (5.11)).
  const double b = rep.r_threshold * (1.0 + 1e-9) + 1e-300;
  const ExactTwoPointTail ex = exact_two_point_tail(c, rep.m1, rep.m2, b, rep.eta_half);
  ++r.exact_checks;
  if (ex.valid) r.markov_exact = ex;
  if (rep.worst_case.sup > rep.eta_half && ex.valid && ex.exceeds_bound) {
    r.verdict = Verdict::falsified;
    r.max_violation = ex.probability_approx - rep.eta_half;
    r.max_violation_is_exact = true;
  } else {
    r.verdict = Verdict::no_violation_found;
    r.note = "worst case over the moment class is below eta/2 (Markov's inequality holds)";
  }
  return r;
}

}  // namespace

std::vector<double> maximize_violation_locally(const Claim& claim, std::span<const double> x0,
                                               std::span<const bool> fixed, double margin, long max_evaluations,
                                               long& evaluations, const Deadline& deadline) {
  Problem P(claim, max_evaluations, deadline);
  P.fix(fixed, x0);
  if (margin > 0.0) P.tighten(margin, x0);
  P.set_strategy("slsqp");
  std::vector<double> xf;
  try {
    xf = local_search(P, P.free_of(x0), max_evaluations);
  } catch (const nlopt::forced_stop&) {
    xf = P.free_of(x0);
  }
  // Prefer the final iterate if it is feasible (with the margin), else the best pooled point.
  std::vector<double> x = P.full_of(xf.data());
  const bool ok = P.feasible_free(xf);
  evaluations += P.evaluations();
  if (ok) return x;
  if (!P.pool().empty()) return P.pool().front().x;
  return {x0.begin(), x0.end()};
}

ClaimResult falsify(const Claim& claim, const FalsifierOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t seed = claim_seed(opt.seed, claim.id, claim.robot);
  ClaimResult r;
  if (claim.id == ClaimId::thm6_markov) {
    r = falsify_markov(claim, opt);
    r.seed = seed;
    r.stopped_by = "closed form";
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }
  r.id = claim.id;
  r.robot = claim.robot;
  r.seed = seed;
  Rng rng(seed);
  const bool lipschitz =
      claim_form(claim.id) == ClaimForm::lipschitz_linear || claim_form(claim.id) == ClaimForm::lipschitz_squared;
  const long budget = std::max(opt.budget, 100L);
  const long search_budget = lipschitz && !opt.stop_at_first_counterexample ? budget * 7 / 10 : budget;
  Problem P(claim, search_budget, opt.deadline);
  ExactOutcome exact;
  const long B = search_budget;
  const long polish_reserve = B / 10;
  const long search_cap = B - polish_reserve;

  auto multistart = [&](long until, bool check_each) {
    std::vector<std::vector<double>> starts;
    for (const auto& c : P.pool()) starts.push_back(P.free_of(c.x));
    std::size_t next = 0;
    while (P.evaluations() + 20 < until && !P.timed_out()) {
      std::vector<double> xs = next < starts.size() ? starts[next++] : random_start(P, rng);
      P.set_strategy("slsqp-multistart");
      const long before = P.evaluations();
      local_search(P, xs, remaining(P, std::min(300L, until - P.evaluations())));
      if (P.evaluations() == before) break;  // nothing left to search (no free coordinate)
      if (check_each && !P.pool().empty() && P.pool().front().violation > 0.0) {
        exact_phase(P, exact, true);
        if (exact.counterexample) return;
      }
    }
  };

  if (opt.stop_at_first_counterexample) {
    multistart(search_cap / 2, true);
  }
  if (!(opt.stop_at_first_counterexample && exact.counterexample)) {
    const std::uint64_t isres_seed = rng.next_u64(), mlsl_seed = rng.next_u64();
    if (P.free_dim() > 0) {
      P.set_strategy("direct-l");
      const std::vector<double> s1 = direct_l(P, remaining(P, B * 15 / 100));
      P.set_strategy("isres");
      const std::vector<double> s2 = isres(P, remaining(P, B * 20 / 100), isres_seed);
      P.set_strategy("mlsl-lds");
      const std::vector<double> s3 = mlsl(P, remaining(P, B * 15 / 100), mlsl_seed);
      // Their final points (possibly slightly infeasible) seed local searches, then the pool, then random starts.
      for (const auto& s : {s1, s2, s3}) {
        P.set_strategy("slsqp-multistart");
        local_search(P, s, remaining(P, 300));
      }
    }
    multistart(search_cap, opt.stop_at_first_counterexample);
    if (!exact.counterexample) {
      if (opt.use_ipopt && claim_is_smooth(claim.id)) {
        // Ipopt may use half of the reserve; the rest is left to the exact phase's rescues.
        const std::vector<Candidate> top(P.pool().begin(),
                                         P.pool().begin() + std::min<std::size_t>(3, P.pool().size()));
        P.set_strategy("ipopt");
        const long ipopt_cap = B - polish_reserve / 2;
        const long saved = P.budget();
        P.set_budget(ipopt_cap);
        for (const auto& c : top) {
          if (P.evaluations() + 50 >= ipopt_cap) break;
          ipopt_refine(P, c.x);
        }
        P.set_budget(saved);
      }
      exact_phase(P, exact, opt.stop_at_first_counterexample);
    }
  }
  r.evaluations = P.evaluations();
  r.exact_checks = exact.checks;

  if (exact.counterexample) {
    r.verdict = Verdict::falsified;
    r.max_violation = exact.counterexample->violation;
    r.max_violation_is_exact = true;
    r.witness = exact_numbers(exact.counterexample_x);
    r.exact = exact.counterexample;
    r.found_by = exact.found_by;
  } else {
    r.verdict = Verdict::no_violation_found;
    if (exact.best_feasible) {
      r.max_violation = exact.best_feasible->violation;
      r.max_violation_is_exact = true;
      r.witness = exact_numbers(exact.best_feasible_x);
      r.exact = exact.best_feasible;
      for (const auto& c : P.pool())
        if (c.x == exact.best_feasible_x) r.found_by = c.found_by;
    } else if (!P.pool().empty()) {
      r.max_violation = P.pool().front().violation;
      r.witness = exact_numbers(P.pool().front().x);
      r.found_by = P.pool().front().found_by;
      r.note = "the largest violation was found in double; its hypotheses did not hold exactly";
    } else {
      r.note = "no point satisfying the hypotheses was found (they may be infeasible for this set)";
    }
  }
  bool timed_out = P.timed_out();
  if (lipschitz && !opt.stop_at_first_counterexample) {
    long ev = 0, ex = 0;
    r.tightest_gamma_h =
        estimate_lipschitz(claim, budget - search_budget, rng.next_u64(), ev, ex, opt.deadline, timed_out);
    r.evaluations += ev;
    r.exact_checks += ex;
  }
  r.stopped_by = timed_out                                                  ? kStoppedByTime
                 : opt.stop_at_first_counterexample && exact.counterexample ? "first counterexample"
                                                                            : kStoppedByEvaluations;
  if (timed_out)
    r.note += std::string(r.note.empty() ? "" : "; ") +
              "the time budget stopped the search before its evaluation budget (the verdict rules are unchanged: "
              "falsified only with an exactly re-checked witness)";
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::vector<ClaimResult> falsify_claims(const ParameterSet& ps, std::span<const ClaimId> ids,
                                        const FalsifierOptions& opt) {
  std::vector<Claim> claims;
  for (ClaimId id : ids)
    for (int robot : distinct_robots(ps)) claims.push_back(make_claim(id, ps, robot));
  std::vector<ClaimResult> results(claims.size());
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = std::min(opt.threads > 0 ? opt.threads : hw, std::max(1, static_cast<int>(claims.size())));
  std::atomic<std::size_t> next{0};
  std::mutex mu;
  int done = 0;
  auto worker = [&] {
    for (std::size_t k = next++; k < claims.size(); k = next++) {
      if (opt.stop && opt.stop->load()) return;
      results[k] = falsify(claims[k], opt);
      const std::lock_guard<std::mutex> lock(mu);
      ++done;
      if (opt.progress) opt.progress(done, static_cast<int>(claims.size()));
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  return results;
}

}  // namespace relsafe::verify
