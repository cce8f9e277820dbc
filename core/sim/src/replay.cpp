#include "relsafe/sim/replay.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/statistics.hpp"

namespace relsafe {
namespace {

/// A log in memory, read like a UwbLogReader.
class MemoryRows {
 public:
  explicit MemoryRows(const UwbLog& log) : log_(log) {}
  const std::string& source() const { return log_.source; }
  const UwbLogHeader& header() const { return log_.header; }
  bool has_truth() const { return log_.has_truth; }
  bool next(UwbLogRow& row) {
    if (next_ >= log_.rows.size()) {
      if (log_.rows.empty()) throw InputError(log_.source, "", "expected at least one data row");
      return false;
    }
    row = log_.rows[next_++];
    return true;
  }
  void rewind() { next_ = 0; }

 private:
  const UwbLog& log_;
  std::size_t next_ = 0;
};

/// The constant bias per pair: the mean of d̃ − d(x_true) over the rows with ground truth in the
/// calibration window (one pass over the rows).
template <class Rows>
RangeVector calibrate_bias(Rows& rows, const TagLayout& layout, const ReplayOptions& opt, ReplayReport& rep) {
  const int nr = layout.num_ranges();
  std::vector<double> sum(static_cast<std::size_t>(nr), 0.0);
  std::vector<int> cnt(static_cast<std::size_t>(nr), 0);
  for (UwbLogRow row; rows.next(row);) {
    if (!row.truth || !(row.t >= opt.calib_t0 && row.t <= opt.calib_t1)) continue;
    const RangeVector d_true = ranges(*row.truth, layout);
    for (int k = 0; k < nr; ++k) {
      if (!std::isfinite(row.ranges(k))) continue;
      sum[static_cast<std::size_t>(k)] += row.ranges(k) - d_true(k);
      ++cnt[static_cast<std::size_t>(k)];
    }
  }
  RangeVector bias = RangeVector::Zero(nr);
  for (int k = 0; k < nr; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    PairReport& pr = rep.pairs[uk];
    if (cnt[uk] == 0)
      throw InputError(rows.source(), pr.name,
                       "expected ground truth and measurements of this pair in the calibration window to calibrate its "
                       "bias");
    bias(k) = sum[uk] / cnt[uk];
    pr.bias = bias(k);
    pr.bias_samples = cnt[uk];
  }
  rows.rewind();
  return bias;
}

template <class Rows>
ReplayReport replay_rows(Rows& rows, const ParameterSet& ps, const ReplayOptions& opt, ReplayStepSink* sink) {
  const TagLayout layout = ps.layout_for(0);
  const int nr = layout.num_ranges();
  ReplayReport rep;
  rep.has_truth = rows.has_truth();

  // Pair names in layout order.
  rep.pairs.resize(static_cast<std::size_t>(nr));
  const int n1 = static_cast<int>(layout.self.cols());
  for (int m = 0; m < layout.other.cols(); ++m)
    for (int n = 0; n < n1; ++n)
      rep.pairs[static_cast<std::size_t>(layout.range_index(n, m))].name = fmt::format("range_{}_{}", n + 1, n1 + m + 1);
  const RangeVector bias = opt.calibrate_bias ? calibrate_bias(rows, layout, opt, rep) : RangeVector::Zero(nr);
  rep.families.reserve(opt.families.size());
  for (Family f : opt.families) rep.families.push_back(FamilyReport{f});
  if (sink) sink->begin(rep);

  UwbLogRow row, prev;
  if (!rows.next(row)) throw InputError(rows.source(), "", "expected at least one data row");
  // Prior estimate.
  RelState x0;
  if (opt.init) x0 = *opt.init;
  else if (rows.header().init) x0 = *rows.header().init;
  else if (row.truth) x0 = *row.truth;
  else
    throw InputError(rows.source(), "init",
                     "expected a prior estimate: --init x,y,psi, a '# init:' header line, or ground truth in the first row");

  RelativeEkf ekf(layout, opt.ekf, x0, opt.P0);
  RunningStats err, head, nees;
  QuantileSketch err_quantiles;  // bounded memory (statistics.hpp)
  std::vector<RunningStats> innovation(static_cast<std::size_t>(nr)), residual(static_cast<std::size_t>(nr));
  const double t_first = row.t;
  ReplayStep st;
  st.family.resize(opt.families.size());
  for (bool first = true;; first = false) {
    if (!first) ekf.predict(prev.u1, prev.u2, row.t - prev.t);  // ZOH of the previous row's velocities
    ++rep.rows;
    rep.duration = row.t - t_first;
    st.t = row.t;
    // Range residuals against ground truth (before any bias correction).
    if (row.truth) {
      const RangeVector d_true = ranges(*row.truth, layout);
      for (int k = 0; k < nr; ++k)
        if (std::isfinite(row.ranges(k))) residual[static_cast<std::size_t>(k)].add(row.ranges(k) - d_true(k));
    }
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
      innovation[static_cast<std::size_t>(k)].add(st.innovation(k));
    }
    ekf.update(d, valid);
    st.x_hat = ekf.state();
    st.P = ekf.covariance();
    st.truth = row.truth;
    st.pos_error = st.heading_error = st.nees = NAN;
    if (row.truth) {
      st.pos_error = (row.truth->head<2>() - st.x_hat.head<2>()).norm();
      st.heading_error = wrap_angle((*row.truth)(2) - st.x_hat(2));
      st.nees = ekf.nees(*row.truth);
      err.add(st.pos_error);
      err_quantiles.add(st.pos_error);
      head.add(st.heading_error);
      nees.add(st.nees);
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
      st.family[f] = fs;
    }
    if (sink) sink->step(st);
    std::swap(prev, row);
    if (!rows.next(row)) break;
  }

  for (int k = 0; k < nr; ++k) {
    PairReport& pr = rep.pairs[static_cast<std::size_t>(k)];
    const RunningStats& in = innovation[static_cast<std::size_t>(k)];
    if (in.count() > 0) {
      pr.innovation_mean = in.mean();
      pr.innovation_rms = in.rms();
    }
    const RunningStats& r = residual[static_cast<std::size_t>(k)];
    if (r.count() > 0) {
      const double mean = r.mean(), ms = r.mean_square();
      pr.truth_residual_mean = mean;
      pr.truth_residual_std = std::sqrt(std::max(ms - mean * mean, 0.0));
    }
  }
  rep.truth_rows = static_cast<int>(err.count());
  if (err.count() > 0) {
    rep.position_rmse = err.rms();
    rep.heading_rmse = head.rms();
    rep.nees_mean = nees.mean();
    const NeesBand band = anees_band(3, err.count());
    rep.nees_band_lo = band.lo;
    rep.nees_band_hi = band.hi;
    rep.error_max = err.max();
    rep.error_p50 = err_quantiles.quantile(0.50);
    rep.error_p95 = err_quantiles.quantile(0.95);
    rep.error_p99 = err_quantiles.quantile(0.99);
    rep.error_quantiles_exact = err_quantiles.exact();
  }
  return rep;
}

}  // namespace

ReplayReport replay_log(UwbLogReader& log, const ParameterSet& ps, const ReplayOptions& opt, ReplayStepSink* sink) {
  return replay_rows(log, ps, opt, sink);
}

ReplayResult replay_log(const UwbLog& log, const ParameterSet& ps, const ReplayOptions& opt) {
  struct Collector final : ReplayStepSink {
    std::vector<ReplayStep> steps;
    void step(const ReplayStep& s) override { steps.push_back(s); }
  } collector;
  collector.steps.reserve(log.rows.size());
  MemoryRows rows(log);
  ReplayResult out;
  out.report = replay_rows(rows, ps, opt, &collector);
  out.steps = std::move(collector.steps);
  return out;
}

void set_replay_estimator(ReplayOptions& ro, const UwbLogHeader& header, const ReplayEstimatorChoice& choice) {
  ro.ekf.Q = choice.Q.value_or(header.Q.value_or(0.0025)) * Mat6::Identity();
  ro.ekf.range_variance = choice.V.value_or(header.V.value_or(0.01));
  ro.ekf.beta = choice.beta.value_or(header.beta.value_or(0.0));
  ro.P0 = choice.P0.value_or(header.P0.value_or(0.1)) * Mat3::Identity();
}

std::string replay_parameter_file(const std::string& log_path, const std::string& params, const std::string& option) {
  if (!params.empty()) return params;
  const std::string ref = uwb_log_params_file(log_path);
  if (ref.empty())
    throw InputError(log_path, "params", "expected " + option + " PARAMS.yaml (the log has no '# params:' line)");
  const std::filesystem::path p =
      std::filesystem::path(ref).is_absolute() ? std::filesystem::path(ref) : std::filesystem::path(log_path).parent_path() / ref;
  return p.lexically_normal().string();
}

}  // namespace relsafe
