#include "relsafe/sim/replay.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "relsafe/sim/input_error.hpp"

namespace relsafe {

void chi2_mean_band(int dof, long n, double& lo, double& hi) {
  const double k = static_cast<double>(dof) * static_cast<double>(n);
  constexpr double z = 1.959963984540054;
  auto q = [k](double zz) {
    const double c = 2.0 / (9.0 * k);
    const double b = 1.0 - c + zz * std::sqrt(c);
    return k * b * b * b;
  };
  lo = q(-z) / static_cast<double>(n);
  hi = q(z) / static_cast<double>(n);
}

namespace {
double quantile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1.0 - f) + v[i + 1] * f : v[i];
}
}  // namespace

ReplayResult replay_log(const UwbLog& log, const ParameterSet& ps, const ReplayOptions& opt) {
  const TagLayout layout = ps.layout_for(0);
  const int nr = layout.num_ranges();
  ReplayResult out;
  ReplayReport& rep = out.report;
  rep.rows = static_cast<int>(log.rows.size());
  rep.duration = log.rows.back().t - log.rows.front().t;
  rep.has_truth = log.has_truth;

  // Prior estimate.
  RelState x0;
  if (opt.init) x0 = *opt.init;
  else if (log.header.init) x0 = *log.header.init;
  else if (log.rows.front().truth) x0 = *log.rows.front().truth;
  else
    throw InputError(log.source, "init",
                     "expected a prior estimate: --init x,y,psi, a '# init:' header line, or ground truth in the first row");

  // Pair names in layout order.
  rep.pairs.resize(static_cast<std::size_t>(nr));
  const int n1 = static_cast<int>(layout.self.cols());
  for (int m = 0; m < layout.other.cols(); ++m)
    for (int n = 0; n < n1; ++n)
      rep.pairs[static_cast<std::size_t>(layout.range_index(n, m))].name = fmt::format("range_{}_{}", n + 1, n1 + m + 1);

  // Range residuals against ground truth and the bias calibration.
  RangeVector bias = RangeVector::Zero(nr);
  {
    std::vector<double> sum(static_cast<std::size_t>(nr), 0.0), sq(static_cast<std::size_t>(nr), 0.0),
        cal_sum(static_cast<std::size_t>(nr), 0.0);
    std::vector<int> cnt(static_cast<std::size_t>(nr), 0), cal_cnt(static_cast<std::size_t>(nr), 0);
    for (const auto& row : log.rows) {
      if (!row.truth) continue;
      const RangeVector d_true = ranges(*row.truth, layout);
      for (int k = 0; k < nr; ++k) {
        if (!std::isfinite(row.ranges(k))) continue;
        const double r = row.ranges(k) - d_true(k);
        const auto uk = static_cast<std::size_t>(k);
        sum[uk] += r;
        sq[uk] += r * r;
        ++cnt[uk];
        if (row.t >= opt.calib_t0 && row.t <= opt.calib_t1) {
          cal_sum[uk] += r;
          ++cal_cnt[uk];
        }
      }
    }
    for (int k = 0; k < nr; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      PairReport& pr = rep.pairs[uk];
      if (cnt[uk] > 0) {
        const double mean = sum[uk] / cnt[uk];
        pr.truth_residual_mean = mean;
        pr.truth_residual_std = std::sqrt(std::max(sq[uk] / cnt[uk] - mean * mean, 0.0));
      }
      if (opt.calibrate_bias) {
        if (cal_cnt[uk] == 0)
          throw InputError(log.source, pr.name,
                           "expected ground truth and measurements of this pair in the calibration window to "
                           "calibrate its bias");
        bias(k) = cal_sum[uk] / cal_cnt[uk];
        pr.bias = bias(k);
        pr.bias_samples = cal_cnt[uk];
      }
    }
  }

  RelativeEkf ekf(layout, opt.ekf, x0, opt.P0);
  rep.families.reserve(opt.families.size());
  for (Family f : opt.families) rep.families.push_back(FamilyReport{f});
  std::vector<double> errors, head_sq, nees;
  std::vector<double> inn_sum(static_cast<std::size_t>(nr), 0.0), inn_sq(static_cast<std::size_t>(nr), 0.0);
  out.steps.reserve(log.rows.size());
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    const UwbLogRow& row = log.rows[i];
    if (i > 0) {
      const UwbLogRow& prev = log.rows[i - 1];
      ekf.predict(prev.u1, prev.u2, row.t - prev.t);  // ZOH of the previous row's velocities
    }
    ReplayStep st;
    st.t = row.t;
    const RangeVector d = row.ranges - bias;
    RangeMask valid(nr);
    for (int k = 0; k < nr; ++k) valid(k) = std::isfinite(d(k));
    const RangeVector d_pred = ranges(ekf.state(), layout);
    st.innovation = d - d_pred;
    st.rejected = RangeMask::Constant(nr, false);
    const RangeMask measured = valid;
    if (opt.gate_sigma > 0.0) rep.rejected += ekf.gate(d, valid, opt.gate_sigma);
    for (int k = 0; k < nr; ++k) {
      PairReport& pr = rep.pairs[static_cast<std::size_t>(k)];
      if (!measured(k)) continue;
      ++pr.measured;
      if (!valid(k)) {
        st.rejected(k) = true;
        ++pr.rejected;
        continue;
      }
      ++pr.used;
      inn_sum[static_cast<std::size_t>(k)] += st.innovation(k);
      inn_sq[static_cast<std::size_t>(k)] += st.innovation(k) * st.innovation(k);
    }
    ekf.update(d, valid);
    st.x_hat = ekf.state();
    st.P = ekf.covariance();
    st.truth = row.truth;
    if (row.truth) {
      st.pos_error = (row.truth->head<2>() - st.x_hat.head<2>()).norm();
      st.heading_error = wrap_angle((*row.truth)(2) - st.x_hat(2));
      st.nees = ekf.nees(*row.truth);
      errors.push_back(st.pos_error);
      head_sq.push_back(st.heading_error * st.heading_error);
      nees.push_back(st.nees);
    }

    // Open-loop analysis of each family at this estimate.
    double min_range = INFINITY;
    for (int k = 0; k < nr; ++k)
      if (valid(k)) min_range = std::min(min_range, d(k));
    for (std::size_t f = 0; f < opt.families.size(); ++f) {
      FilterConfig cfg;
      cfg.family = opt.families[f];
      cfg.params = ps.condition_params(0);
      cfg.box = ps.limits.v;
      cfg.activation_range = opt.activation_range;
      ReplayFamilyStep fs;
      const Vec2 p_hat = st.x_hat.head<2>();
      if (row.vref1) {
        const FilterOutput fo = filter_velocity(cfg, *row.vref1, p_hat, min_range, ekf.position_covariance());
        fs.v = fo.v;
        fs.active = fo.active;
        fs.infeasible = fo.active && !fo.feasible;
        fs.constraint_value = fo.constraint_value;
      } else {
        fs.v = row.u1.v;
        ConditionParams<double> c = cfg.params;
        if (cfg.family == Family::thm6) {
          const ErrorMoments mom = moments_from_covariance(ekf.position_covariance());
          c.m1 = mom.m1;
          c.m2 = mom.m2;
        }
        fs.constraint_value = -family_halfplane<double>(cfg.family, p_hat, c).slack(fs.v);
        fs.active = min_range < opt.activation_range;
      }
      if (fs.active && row.truth) {
        const Vec2 p = row.truth->head<2>();
        fs.true_violation = cor1_halfplane<double>(p, cfg.params).slack(fs.v) < 0.0;  // (4.5) at the truth
      }
      FamilyReport& fr = rep.families[f];
      fr.active_steps += fs.active;
      fr.infeasible_steps += fs.infeasible;
      fr.true_violation_steps += fs.true_violation;
      if (fs.active) fr.max_constraint_value = std::max(fr.max_constraint_value, fs.constraint_value);
      st.family.push_back(fs);
    }
    out.steps.push_back(std::move(st));
  }

  for (int k = 0; k < nr; ++k) {
    PairReport& pr = rep.pairs[static_cast<std::size_t>(k)];
    if (pr.used > 0) {
      pr.innovation_mean = inn_sum[static_cast<std::size_t>(k)] / pr.used;
      pr.innovation_rms = std::sqrt(inn_sq[static_cast<std::size_t>(k)] / pr.used);
    }
  }
  rep.truth_rows = static_cast<int>(errors.size());
  if (!errors.empty()) {
    double sq = 0.0, hs = 0.0, ns = 0.0;
    for (double e : errors) sq += e * e;
    for (double h : head_sq) hs += h;
    for (double n : nees) ns += n;
    const double n = static_cast<double>(errors.size());
    rep.position_rmse = std::sqrt(sq / n);
    rep.heading_rmse = std::sqrt(hs / n);
    rep.nees_mean = ns / n;
    chi2_mean_band(3, static_cast<long>(errors.size()), rep.nees_band_lo, rep.nees_band_hi);
    rep.error_max = *std::max_element(errors.begin(), errors.end());
    rep.error_p50 = quantile(errors, 0.50);
    rep.error_p95 = quantile(errors, 0.95);
    rep.error_p99 = quantile(errors, 0.99);
  }
  return out;
}

}  // namespace relsafe
