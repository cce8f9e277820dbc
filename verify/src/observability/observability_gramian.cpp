#include "relsafe/verify/observability_gramian.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "observability_kernel.hpp"
#include "relsafe/sim/scenario.hpp"
#include "relsafe/sim/simulator.hpp"

namespace relsafe::verify {

Mat3 observability_gramian(std::span<const TrajectoryStep> window, const TagLayout& layout, double variance,
                           double Ts) {
  if (!(variance > 0.0)) throw std::invalid_argument("observability_gramian: range variance must be > 0");
  Mat3 W = Mat3::Zero();
  Mat3 Phi = Mat3::Identity();
  for (std::size_t j = 0; j < window.size(); ++j) {
    const TrajectoryStep& st = window[j];
    const RangeJacobian H = relative_range_jacobian(st.x, layout);  // (4.28)
    const RangeJacobian HPhi = H * Phi;
    W.noalias() += HPhi.transpose() * HPhi;
    if (j + 1 < window.size()) Phi = discrete_transition_jacobian(st.x, st.u_self, st.u_other, Ts) * Phi;  // (4.26)
  }
  return W / variance;
}

std::vector<GramianSample> sliding_observability_gramian(std::span<const TrajectoryStep> traj, const TagLayout& layout,
                                                         double variance, const GramianOptions& opt) {
  if (opt.window < 1) throw std::invalid_argument("sliding_observability_gramian: window must be >= 1 step");
  std::vector<GramianSample> out;
  const int n = static_cast<int>(traj.size());
  const int N = opt.window;
  if (n < N) return out;
  out.reserve(static_cast<std::size_t>(n - N + 1));
  for (int k = N - 1; k < n; ++k) {
    GramianSample s;
    s.k = k;
    s.t = opt.t0 + k * opt.Ts;
    s.gramian = symmetric_spectrum(observability_gramian(
        traj.subspan(static_cast<std::size_t>(k - N + 1), static_cast<std::size_t>(N)), layout, variance, opt.Ts));
    s.snapshot = detail::gram_spectrum(relative_range_jacobian(traj[static_cast<std::size_t>(k)].x, layout), variance);
    s.min_distance = std::numeric_limits<double>::infinity();
    for (int j = k - N + 1; j <= k; ++j)
      s.min_distance = std::min(s.min_distance, traj[static_cast<std::size_t>(j)].x.head<2>().norm());
    s.gramian_rank = s.gramian.rank(opt.rank_tolerance);
    s.snapshot_rank = s.snapshot.rank(opt.rank_tolerance);
    out.push_back(s);
  }
  return out;
}

std::vector<PoorWindow> poor_windows(const std::vector<GramianSample>& samples, double threshold,
                                     const GramianOptions& opt) {
  std::vector<PoorWindow> out;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const GramianSample& s = samples[i];
    const bool poor = s.gramian.lambda_min() < threshold;
    const bool continues = !out.empty() && i > 0 && out.back().k_last == samples[i - 1].k &&
                           samples[i - 1].gramian.lambda_min() < threshold;
    if (!poor) continue;
    if (!continues) {
      PoorWindow w;
      w.k_first = s.k;
      w.t_from = opt.t0 + (s.k - opt.window + 1) * opt.Ts;
      w.min_lambda = s.gramian.lambda_min();
      w.t_min = s.t;
      w.min_distance = s.min_distance;
      out.push_back(w);
    }
    PoorWindow& w = out.back();
    w.k_last = s.k;
    w.t_to = s.t;
    ++w.samples;
    w.min_distance = std::min(w.min_distance, s.min_distance);
    if (s.gramian.lambda_min() < w.min_lambda) {
      w.min_lambda = s.gramian.lambda_min();
      w.t_min = s.t;
    }
  }
  return out;
}

GramianRunSummary summarize_gramian_run(const std::vector<GramianSample>& samples, double threshold, double near_range,
                                        const GramianOptions& opt) {
  GramianRunSummary r;
  r.threshold = threshold;
  r.windows = samples.size();
  for (const GramianSample& s : samples) {
    const bool poor = s.gramian.lambda_min() < threshold;
    r.poor_windows += poor ? 1 : 0;
    r.poor_windows_near += (poor && s.min_distance < near_range) ? 1 : 0;
    r.min_lambda_min = std::min(r.min_lambda_min, s.gramian.lambda_min());
    r.snapshot_rank_deficient_steps += s.snapshot_rank < 3 ? 1 : 0;
    r.restored_by_motion_steps += (s.snapshot_rank < 3 && s.gramian_rank == 3) ? 1 : 0;
  }
  r.poor = poor_windows(samples, threshold, opt);
  return r;
}

std::array<std::vector<GramianSample>, 2> simulated_run_gramians(const Scenario& sc, std::span<const StepRecord> steps,
                                                                 GramianOptions opt) {
  std::array<std::vector<GramianSample>, 2> out;
  if (opt.window < 1 || steps.empty()) return out;
  const double var = range_variance(sc.params.range_noise).value;
  opt.Ts = sc.estimator.Ts;
  opt.t0 = steps.front().t;
  for (std::size_t i = 0; i < 2; ++i) {
    std::vector<TrajectoryStep> traj;
    traj.reserve(steps.size());
    for (const StepRecord& r : steps) {
      TrajectoryStep st;
      st.x = r.rel_true[i];
      st.u_self = Twist2{r.v[i], r.omega[i]};
      st.u_other = Twist2{r.v[1 - i], r.omega[1 - i]};
      traj.push_back(st);
    }
    out[i] = sliding_observability_gramian(traj, sc.params.layout_for(static_cast<int>(i)), var, opt);
  }
  return out;
}

}  // namespace relsafe::verify
