// The adversarial sensor-geometry search (sensor_geometry.hpp): seeded multistart NLopt LN_COBYLA over
// the relative pose and, optionally, the tag positions on both bodies, minimizing λ_min(Hᵀ V⁻¹ H).
#include <fmt/format.h>
#include <nlopt.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <thread>

#include "observability_kernel.hpp"
#include "relsafe/core/random.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/verify/sensor_geometry.hpp"

namespace relsafe::verify {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kMaxSearchDistance = 1e100;

/// Decision variables: [ρ_i, θ_i] per searched tag (own tags first), then [r, β, ψ] of the pose,
/// p = r (cos β, sin β). Polar tag coordinates keep the reach constraint a bound.
struct Problem {
  const TagLayout* fixed = nullptr;
  GeometrySearchOptions opt;
  double variance = 1.0;
  int n_tag_vars() const { return opt.search_layout ? 2 * (opt.tags_self + opt.tags_other) : 0; }
  int n_vars() const { return n_tag_vars() + 3; }

  void decode(const double* v, TagLayout& layout, RelState& x) const {
    if (opt.search_layout) {
      layout.self.resize(2, opt.tags_self);
      layout.other.resize(2, opt.tags_other);
      for (int i = 0; i < opt.tags_self + opt.tags_other; ++i) {
        const double rho = v[2 * i], th = v[2 * i + 1];
        const Vec2 t(rho * std::cos(th), rho * std::sin(th));
        if (i < opt.tags_self) layout.self.col(i) = t;
        else layout.other.col(i - opt.tags_self) = t;
      }
    } else {
      layout = *fixed;
    }
    const double* pv = v + n_tag_vars();
    x = RelState(pv[0] * std::cos(pv[1]), pv[0] * std::sin(pv[1]), pv[2]);
  }
  void bounds(std::vector<double>& lo, std::vector<double>& hi) const {
    lo.clear();
    hi.clear();
    for (int i = 0; i < n_tag_vars() / 2; ++i) {
      lo.insert(lo.end(), {0.0, -kPi});
      hi.insert(hi.end(), {opt.reach, kPi});
    }
    lo.insert(lo.end(), {opt.r_min, -kPi, -kPi});
    hi.insert(hi.end(), {opt.r_max, kPi, kPi});
  }
  /// Constraint values g ≤ 0: one per same-robot tag pair (separation), then the collinearity margin.
  int n_constraints() const {
    int c = 0;
    if (opt.search_layout) c += opt.tags_self * (opt.tags_self - 1) / 2 + opt.tags_other * (opt.tags_other - 1) / 2;
    if (opt.collinearity_margin > 0.0) ++c;
    return c;
  }
  void constraints(const TagLayout& layout, const RelState& x, double* g) const {
    int c = 0;
    if (opt.search_layout) {
      for (const TagMatrix* T : {&layout.self, &layout.other})
        for (Eigen::Index a = 0; a < T->cols(); ++a)
          for (Eigen::Index b = a + 1; b < T->cols(); ++b) g[c++] = opt.min_separation - (T->col(a) - T->col(b)).norm();
    }
    if (opt.collinearity_margin > 0.0) g[c++] = opt.collinearity_margin - collinearity_width(tag_points_at(x, layout));
  }
};

struct StartState {
  const Problem* pb = nullptr;
  long long evaluations = 0;
};

double objective_cb(unsigned, const double* v, double*, void* data) {  // derivative-free: no gradient
  auto* s = static_cast<StartState*>(data);
  ++s->evaluations;
  TagLayout layout;
  RelState x;
  s->pb->decode(v, layout, x);
  return information_objective(x, layout, s->pb->variance);
}

void constraints_cb(unsigned m, double* result, unsigned, const double* v, double*, void* data) {
  auto* s = static_cast<StartState*>(data);
  TagLayout layout;
  RelState x;
  s->pb->decode(v, layout, x);
  s->pb->constraints(layout, x, result);
  (void)m;
}

GeometryWitness make_witness(const Problem& pb, const std::vector<double>& v, int start) {
  GeometryWitness w;
  w.start = start;
  pb.decode(v.data(), w.layout, w.pose);
  w.pose(2) = wrap_angle(w.pose(2));
  w.spectrum = information_spectrum_at(w.pose, w.layout, pb.variance);
  w.rank = w.spectrum.rank(pb.opt.rank_tolerance);
  w.objective = w.spectrum.lambda_min();
  const TagPoints tp = tag_points_at(w.pose, w.layout);
  w.flags = degeneracy_flags(tp);
  w.collinearity_width = collinearity_width(tp);
  std::vector<double> g(static_cast<std::size_t>(pb.n_constraints()));
  if (!g.empty()) pb.constraints(w.layout, w.pose, g.data());
  w.feasible = std::all_of(g.begin(), g.end(), [](double c) { return c <= 1e-9; });
  return w;
}

bool same_witness(const GeometryWitness& a, const GeometryWitness& b, double r_scale) {
  if ((a.pose.head<2>() - b.pose.head<2>()).norm() > 1e-3 * r_scale) return false;
  if (std::abs(wrap_angle(a.pose(2) - b.pose(2))) > 1e-3) return false;
  if (a.layout.self.cols() != b.layout.self.cols() || a.layout.other.cols() != b.layout.other.cols()) return false;
  return (a.layout.self - b.layout.self).cwiseAbs().maxCoeff() <= 1e-4 &&
         (a.layout.other - b.layout.other).cwiseAbs().maxCoeff() <= 1e-4;
}

}  // namespace

GeometrySearchResult search_sensor_geometry(const TagLayout& layout, double variance,
                                            const GeometrySearchOptions& opt) {
  if (!(opt.r_min > 0.0) || !(opt.r_max >= opt.r_min))
    throw std::invalid_argument("search_sensor_geometry: expected 0 < r_min <= r_max");
  // COBYLA squares its coordinates internally and loops forever once they overflow (about 1e154),
  // without calling back: no time budget could stop it.
  if (!(opt.r_max <= kMaxSearchDistance))
    throw InputError("sensor-geometry search", "r_max (domain.rho_max)",
                     fmt::format("expected at most {:g} m (the optimizer's arithmetic overflows beyond), got {:g}",
                                 kMaxSearchDistance, opt.r_max));
  if (!(variance > 0.0)) throw std::invalid_argument("search_sensor_geometry: range variance must be > 0");
  if (opt.starts < 1 || opt.evaluations_per_start < 10)
    throw std::invalid_argument("search_sensor_geometry: expected starts >= 1 and evaluations_per_start >= 10");
  if (opt.search_layout) {
    if (!(opt.reach > 0.0)) throw std::invalid_argument("search_sensor_geometry: expected reach > 0");
    if (opt.tags_self < 1 || opt.tags_self > kMaxTags || opt.tags_other < 1 || opt.tags_other > kMaxTags)
      throw std::invalid_argument("search_sensor_geometry: expected 1 to kMaxTags tags per robot");
    if (!(opt.min_separation >= 0.0) || opt.min_separation > 2.0 * opt.reach)
      throw std::invalid_argument("search_sensor_geometry: expected 0 <= min_separation <= 2 reach");
  } else if (layout.self.cols() < 1 || layout.other.cols() < 1) {
    throw std::invalid_argument("search_sensor_geometry: the fixed layout needs a tag on each robot");
  }

  Problem pb;
  pb.fixed = &layout;
  pb.opt = opt;
  pb.variance = variance;
  std::vector<double> lo, hi;
  pb.bounds(lo, hi);
  const int n = pb.n_vars();
  const int m = pb.n_constraints();

  const int n_init = static_cast<int>(opt.initial_poses.size());
  const int total = n_init + opt.starts;
  std::vector<GeometryWitness> found(static_cast<std::size_t>(total));
  std::vector<long long> evals(static_cast<std::size_t>(total), 0);
  std::vector<char> ran(static_cast<std::size_t>(total), 0);
  std::atomic<int> next{0};
  std::atomic<bool> timed_out{false};
  auto worker = [&] {
    for (int k = next.fetch_add(1); k < total; k = next.fetch_add(1)) {
      if (opt.deadline.passed()) {  // between starts: no new start after the deadline
        timed_out = true;
        return;
      }
      Rng rng(run_seed(opt.seed, static_cast<std::uint64_t>(k)));
      std::vector<double> v(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i)
        v[static_cast<std::size_t>(i)] = rng.uniform(lo[static_cast<std::size_t>(i)], hi[static_cast<std::size_t>(i)]);
      if (k < n_init) {  // a given pose, clamped into the bounds
        const RelState& x0 = opt.initial_poses[static_cast<std::size_t>(k)];
        double* pv = v.data() + pb.n_tag_vars();
        pv[0] = std::clamp(x0.head<2>().norm(), opt.r_min, opt.r_max);
        pv[1] = std::atan2(x0(1), x0(0));
        pv[2] = wrap_angle(x0(2));
      }
      StartState st{&pb, 0};
      nlopt_opt o = nlopt_create(NLOPT_LN_COBYLA, static_cast<unsigned>(n));
      nlopt_set_lower_bounds(o, lo.data());
      nlopt_set_upper_bounds(o, hi.data());
      nlopt_set_min_objective(o, objective_cb, &st);
      std::vector<double> tol(static_cast<std::size_t>(m), 1e-12);
      if (m > 0) nlopt_add_inequality_mconstraint(o, static_cast<unsigned>(m), constraints_cb, &st, tol.data());
      nlopt_set_maxeval(o, opt.evaluations_per_start);
      if (opt.deadline.set()) nlopt_set_maxtime(o, std::max(1e-3, opt.deadline.remaining()));
      nlopt_set_xtol_rel(o, 1e-12);
      nlopt_set_ftol_abs(o, 0.0);
      double f = 0.0;
      // Any return code: the last point is kept and re-evaluated.
      if (nlopt_optimize(o, v.data(), &f) == NLOPT_MAXTIME_REACHED) timed_out = true;
      nlopt_destroy(o);
      ran[static_cast<std::size_t>(k)] = 1;
      found[static_cast<std::size_t>(k)] = make_witness(pb, v, k);
      evals[static_cast<std::size_t>(k)] = st.evaluations;
    }
  };
  int threads = opt.threads > 0 ? opt.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::clamp(threads, 1, total);
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();

  GeometrySearchResult res;
  res.options = opt;
  res.algorithm = "NLopt LN_COBYLA, multistart from seeded uniform starts (relsafe::Rng, run_seed(seed, k))";
  for (long long e : evals) res.evaluations += e;
  res.starts_run = static_cast<int>(std::count(ran.begin(), ran.end(), 1));
  if (timed_out) res.stopped_by = kStoppedByTime;
  std::vector<const GeometryWitness*> order;
  for (std::size_t k = 0; k < found.size(); ++k)
    if (ran[k]) order.push_back(&found[k]);
  std::stable_sort(order.begin(), order.end(), [](const GeometryWitness* a, const GeometryWitness* b) {
    if (a->feasible != b->feasible) return a->feasible;
    return a->objective < b->objective;
  });
  for (const GeometryWitness* w : order) {
    if (static_cast<int>(res.best.size()) >= std::max(1, opt.keep)) break;
    bool dup = false;
    for (const auto& b : res.best) dup = dup || same_witness(*w, b, opt.r_max);
    if (!dup) res.best.push_back(*w);
  }
  return res;
}

}  // namespace relsafe::verify
