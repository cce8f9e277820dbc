#include "relsafe/sim/replay.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "relsafe/core/mirror_twin.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/statistics.hpp"

namespace relsafe {

const char* bias_calibration_name(BiasCalibration b) {
  switch (b) {
    case BiasCalibration::none: return "none";
    case BiasCalibration::constant: return "constant";
    case BiasCalibration::affine: return "affine";
  }
  return "none";
}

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
    log_.rows.get(next_++, row);
    return true;
  }
  void rewind() { next_ = 0; }

 private:
  const UwbLog& log_;
  std::size_t next_ = 0;
};

/// x₂₁² from x₁₂¹: p₂₁² = −R(ψ₁₂)ᵀ p₁₂¹, ψ₂₁ = −ψ₁₂.
RelState inverse_relative_state(const RelState& x) {
  RelState y;
  y.head<2>() = -(rotation(x(2)).transpose() * x.head<2>());
  y(2) = wrap_angle(-x(2));
  return y;
}

/// The rows of a log as one robot's view: robot 1's as written; robot 2's with the pairs in its layout
/// order, the velocities exchanged, the truth inverted and its own nominal velocity.
template <class Rows>
class ViewRows {
 public:
  ViewRows(Rows& rows, int view, const TagLayout& layout1) : rows_(rows), view_(view), layout1_(layout1) {}
  const std::string& source() const { return rows_.source(); }
  bool next(UwbLogRow& row) {
    if (!rows_.next(row)) return false;
    if (view_ == 2) {
      row.ranges = swap_pair_order(row.ranges, layout1_);
      row.range_std = swap_pair_order(row.range_std, layout1_);
      std::swap(row.u1, row.u2);
      if (row.truth) row.truth = inverse_relative_state(*row.truth);
      row.vref1 = row.vref2;
    }
    return true;
  }
  void rewind() { rows_.rewind(); }

 private:
  Rows& rows_;
  int view_;
  TagLayout layout1_;
};

bool in_window(double t, const ReplayOptions& o) { return t >= o.calib_t0 && t <= o.calib_t1; }

/// d̂ = c + (1 + s)·d(x), the range model with its bias, R = R(ψ) given.
RangeVector biased_ranges(const Vec2& p, const Mat2& R, const TagLayout& layout, const RangeBias& bias) {
  RangeVector d = ranges(p, R, layout);
  if (bias.kind == RangeBias::Kind::none) return d;
  RangeJacobian H(d.size(), 3);
  H.setZero();
  bias.apply(d, H);
  return d;
}

RangeVector biased_ranges(const RelState& x, const TagLayout& layout, const RangeBias& bias) {
  return biased_ranges(x.head<2>(), rotation(x(2)), layout, bias);
}

/// RMS of the range residuals d̃ − d̂(x) over the valid pairs.
double range_residual_rms(const RelState& x, const RangeVector& d, const RangeMask& valid, const TagLayout& layout,
                          const RangeBias& bias) {
  const RangeVector r = d - biased_ranges(x, layout, bias);
  double s = 0.0;
  int n = 0;
  for (Eigen::Index k = 0; k < r.size(); ++k)
    if (valid(k) && std::isfinite(r(k))) {
      s += r(k) * r(k);
      ++n;
    }
  return n > 0 ? std::sqrt(s / n) : 0.0;
}

/// Pass 1: the bias per pair by least squares over the rows with ground truth in the window.
template <class Rows>
RangeBias calibrate_bias(Rows& rows, const TagLayout& layout, const ReplayOptions& opt, ReplayReport& rep) {
  const int nr = layout.num_ranges();
  struct Sums {
    double n = 0, d = 0, dd = 0, r = 0, dr = 0;
  };
  std::vector<Sums> s(static_cast<std::size_t>(nr));
  double t_lo = INFINITY, t_hi = -INFINITY;
  int rows_in_window = 0;
  for (UwbLogRow row; rows.next(row);) {
    t_lo = std::min(t_lo, row.t);
    t_hi = std::max(t_hi, row.t);
    if (!in_window(row.t, opt)) continue;
    ++rows_in_window;
    if (!row.truth) continue;
    ++rep.calibration_rows;
    const RangeVector d_true = ranges(*row.truth, layout);
    for (int k = 0; k < nr; ++k) {
      if (!std::isfinite(row.ranges(k))) continue;
      Sums& a = s[static_cast<std::size_t>(k)];
      const double d = d_true(k), r = row.ranges(k) - d;
      a.n += 1;
      a.d += d;
      a.dd += d * d;
      a.r += r;
      a.dr += d * r;
    }
  }
  rows.rewind();
  if (rows_in_window == 0)
    throw InputError(
        "--calibrate-bias", "",
        fmt::format("expected a calibration window that holds rows of the log (its rows span {} to {} s), got "
                    "{}:{}",
                    t_lo, t_hi, opt.calib_t0, opt.calib_t1));
  RangeVector c = RangeVector::Zero(nr), sl = RangeVector::Zero(nr);
  for (int k = 0; k < nr; ++k) {
    const Sums& a = s[static_cast<std::size_t>(k)];
    PairReport& pr = rep.pairs[static_cast<std::size_t>(k)];
    if (a.n == 0)
      throw InputError(rows.source(), pr.name,
                       "expected ground truth and measurements of this pair in the calibration window to calibrate its "
                       "bias");
    if (opt.calibrate_bias == BiasCalibration::affine) {
      // Normal equations of r = c + s·d.
      const double det = a.n * a.dd - a.d * a.d;
      if (!(det > 1e-9 * a.n * a.n))
        throw InputError(rows.source(), pr.name,
                         "expected the calibration window to hold a spread of distances for an affine bias (use "
                         "--bias-model constant)");
      sl(k) = (a.n * a.dr - a.d * a.r) / det;
      c(k) = (a.r - sl(k) * a.d) / a.n;
      if (!(sl(k) > -1.0)) throw InputError(rows.source(), pr.name, "expected a calibrated bias slope > -1");
    } else {
      c(k) = a.r / a.n;
    }
    pr.bias = c(k);
    pr.bias_slope = sl(k);
    pr.bias_samples = static_cast<int>(a.n);
  }
  return opt.calibrate_bias == BiasCalibration::affine ? RangeBias::affine(c, sl) : RangeBias::constant(c);
}

/// Pass 2: the residuals after the bias model over the window: σ_c² the mean product of two different
/// pairs' residuals of a row (the error they share), σ_k² each pair's mean square minus σ_c².
template <class Rows>
void calibrate_noise(Rows& rows, const TagLayout& layout, const RangeBias& bias, const ReplayOptions& opt,
                     ReplayReport& rep, EkfConfig& cfg) {
  const int nr = layout.num_ranges();
  std::vector<RunningStats> sq(static_cast<std::size_t>(nr));
  double cross = 0.0, cross_n = 0.0;
  for (UwbLogRow row; rows.next(row);) {
    if (!row.truth || !in_window(row.t, opt)) continue;
    const RangeVector e = row.ranges - biased_ranges(*row.truth, layout, bias);
    double sum = 0.0, sum2 = 0.0;
    int m = 0;
    for (int k = 0; k < nr; ++k) {
      if (!std::isfinite(e(k))) continue;
      sum += e(k);
      sum2 += e(k) * e(k);
      ++m;
      sq[static_cast<std::size_t>(k)].add(e(k) * e(k));
    }
    cross += sum * sum - sum2;
    cross_n += static_cast<double>(m) * (m - 1);
  }
  rows.rewind();
  const double common = cross_n > 0 ? std::max(cross / cross_n, 0.0) : 0.0;
  constexpr double kVarianceFloor = 1e-6;  // m²: (1 mm)²
  RangeVector var(nr);
  for (int k = 0; k < nr; ++k) {
    var(k) = std::max(sq[static_cast<std::size_t>(k)].mean() - common, kVarianceFloor);
    rep.pairs[static_cast<std::size_t>(k)].noise_variance = var(k);
  }
  rep.common_mode_variance = common;
  cfg.common_mode_variance = common;
  cfg.pair_variance = var;
}

/// The EKF or the twin-aware bank behind one interface.
class Estimator {
 public:
  Estimator(const ReplayOptions& o, const TagLayout& layout, const EkfConfig& cfg, const RelState& x0, const Mat3& P0)
      : kind_(o.estimator), layout_(layout), cfg_(cfg), twin_cfg_(o.twin) {
    reset(x0, P0);
  }
  void reset(const RelState& x0, const Mat3& P0) {
    if (kind_ == EstimatorKind::twin_ekf) twin_.emplace(layout_, cfg_, twin_cfg_, x0, P0);
    else ekf_.emplace(layout_, cfg_, x0, P0);
  }
  void predict(const Twist2& u1, const Twist2& u2, double dt) {
    if (twin_) twin_->predict(u1, u2, dt);
    else ekf_->predict(u1, u2, dt);
  }
  /// The twin bank gates with its dominant hypothesis.
  int gate(const RangeVector& d, RangeMask& valid, double sigma, const RangeVector& row_variance) const {
    return twin_ ? twin_->hypothesis(twin_->dominant()).gate(d, valid, sigma)
                 : ekf_->gate(d, valid, sigma, row_variance);
  }
  void update(const RangeVector& d, const RangeMask& valid, const RangeVector& row_variance) {
    if (twin_) twin_->update(d, valid);
    else if (row_variance.size() > 0) ekf_->update(d, valid, row_variance);
    else ekf_->update(d, valid);
  }
  const RelState& state() const { return twin_ ? twin_->state() : ekf_->state(); }
  /// rotation(ψ̂), bit for bit (the EKF keeps the one of its Euler prediction).
  Mat2 heading_rotation() const { return twin_ ? rotation(twin_->state()(2)) : ekf_->heading_rotation(); }
  const Mat3& covariance() const { return twin_ ? twin_->covariance() : ekf_->covariance(); }
  Mat2 position_covariance() const { return covariance().topLeftCorner<2, 2>(); }
  double nees(const RelState& truth) const { return twin_ ? twin_->nees(truth) : ekf_->nees(truth); }
  bool takes_row_variance() const { return !twin_; }

 private:
  EstimatorKind kind_;
  TagLayout layout_;
  EkfConfig cfg_;
  TwinEkfConfig twin_cfg_;
  std::optional<RelativeEkf> ekf_;
  std::optional<TwinEkf> twin_;
};

/// RMSE and NEES of a set of rows.
struct AccuracyStats {
  RunningStats err, head, nees;
  void add(double e, double h, double n) {
    err.add(e);
    head.add(h);
    nees.add(n);
  }
  AccuracyReport report() const {
    AccuracyReport a;
    a.rows = static_cast<int>(err.count());
    if (err.count() == 0) return a;
    a.position_rmse = err.rms();
    a.heading_rmse = head.rms();
    a.nees_mean = nees.mean();
    const NeesBand band = anees_band(3, err.count());
    a.nees_band_lo = band.lo;
    a.nees_band_hi = band.hi;
    return a;
  }
};

/// Residual statistics of one pair before and after the bias model.
struct ResidualAccumulator {
  RunningStats before, after;
  ResidualStats report() const {
    ResidualStats r;
    r.samples = static_cast<int>(before.count());
    if (r.samples == 0) return r;
    r.mean_before = before.mean();
    r.rms_before = before.rms();
    r.mean_after = after.mean();
    r.rms_after = after.rms();
    return r;
  }
};

/// The rejected fraction of the gate over the last `window` rows (a ring of per-row counts).
class LockoutDetector {
 public:
  explicit LockoutDetector(int window) : ring_(static_cast<std::size_t>(std::max(window, 1))) {}
  /// Adds a row; true when the window is full and more than `fraction` of its measured ranges were rejected.
  bool add(int measured, int rejected, double fraction) {
    auto& slot = ring_[next_];
    measured_ += measured - slot.first;
    rejected_ += rejected - slot.second;
    slot = {measured, rejected};
    next_ = (next_ + 1) % ring_.size();
    filled_ = std::min(filled_ + 1, ring_.size());
    return filled_ == ring_.size() && measured_ > 0 && rejected_ > fraction * measured_;
  }
  double fraction() const { return measured_ > 0 ? static_cast<double>(rejected_) / measured_ : 0.0; }
  void clear() {
    std::fill(ring_.begin(), ring_.end(), std::pair<int, int>{0, 0});
    measured_ = rejected_ = 0;
    filled_ = next_ = 0;
  }

 private:
  std::vector<std::pair<int, int>> ring_;
  long long measured_ = 0, rejected_ = 0;
  std::size_t filled_ = 0, next_ = 0;
};

template <class RawRows>
ReplayReport replay_rows(RawRows& raw, const ParameterSet& ps, const ReplayOptions& opt, ReplayStepSink* sink) {
  if (opt.view != 1 && opt.view != 2) throw InputError("--view", "", "expected 1 or 2");
  if (opt.families.size() > kMaxReplayFamilies)
    throw InputError("--families", "",
                     fmt::format("expected at most {} families, got {}", kMaxReplayFamilies, opt.families.size()));
  const TagLayout layout1 = ps.layout_for(0);
  const TagLayout layout = ps.layout_for(opt.view - 1);
  ViewRows<RawRows> rows(raw, opt.view, layout1);
  const int nr = layout.num_ranges();
  ReplayReport rep;
  rep.view = opt.view;
  rep.has_truth = raw.has_truth();
  const TwinStructure twin = twin_structure(layout);
  rep.layout_has_twin = twin.exists();
  const double l = opt.unicycle_offset;
  const bool unicycle = l != 0.0;
  if (!(l >= 0.0 && l < ps.R))
    throw InputError(
        "--unicycle", "",
        fmt::format(
            "expected the unicycles' offset l of the steered point, 0 < l < R = {:g} m (0: holonomic robots), got {}",
            ps.R, l));
  rep.unicycle_offset = l;
  if (unicycle) rep.turn_rate_limit = unicycle_turn_rate_limit(ps.limits);
  RunningStats lateral_speed, forward_speed;

  // Pair names as the log writes them (robot 1's tag numbering), in this view's layout order.
  rep.pairs.resize(static_cast<std::size_t>(nr));
  const int n1 = static_cast<int>(layout1.self.cols());
  for (int m = 0; m < layout.other.cols(); ++m)
    for (int n = 0; n < layout.self.cols(); ++n) {
      const int tag1 = opt.view == 1 ? n : m, tag2 = opt.view == 1 ? m : n;
      rep.pairs[static_cast<std::size_t>(layout.range_index(n, m))].name =
          fmt::format("range_{}_{}", tag1 + 1, n1 + tag2 + 1);
    }
  EkfConfig cfg = opt.view == 1 ? opt.ekf : opt.ekf.swapped(layout1);
  if (opt.calibrate_noise && opt.calibrate_bias == BiasCalibration::none)
    throw InputError("--calibrate-noise", "",
                     "expected a bias model too (--calibrate-bias): the noise is what the bias model leaves");
  if (opt.calibrate_bias != BiasCalibration::none) {
    cfg.bias = calibrate_bias(rows, layout, opt, rep);
    rep.calibrated = true;
    if (opt.calibrate_noise) calibrate_noise(rows, layout, cfg.bias, opt, rep, cfg);
  }
  rep.families.reserve(opt.families.size());
  for (Family f : opt.families) rep.families.push_back(FamilyReport{f});
  if (sink) sink->begin(rep);

  UwbLogRow row;
  struct {
    double t = 0.0;
    Twist2 u1, u2;
  } prev;  // what the next row's prediction holds (not the whole row: its range storage is large)
  if (!rows.next(row)) throw InputError(rows.source(), "", "expected at least one data row");
  // Prior estimate (robot 2's: the inverse of robot 1's prior).
  std::optional<RelState> prior = opt.init ? opt.init : raw.header().init;
  if (prior && opt.view == 2) prior = inverse_relative_state(*prior);
  if (!prior && row.truth) prior = *row.truth;
  if (!prior)
    throw InputError(
        rows.source(), "init",
        "expected a prior estimate: --init x,y,psi, a '# init:' header line, or ground truth in the first row");
  const Mat3& P0 = opt.P0;  // the same diagonal in either view
  Estimator est(opt, layout, cfg, *prior, P0);
  const double configured_variance = cfg.range_variance;
  RangeVector row_variance;

  AccuracyStats all, in_sample, out_of_sample;
  QuantileSketch err_quantiles;  // bounded memory (statistics.hpp)
  RunningStats err_square;
  std::vector<RunningStats> innovation(static_cast<std::size_t>(nr)), residual(static_cast<std::size_t>(nr));
  std::vector<ResidualAccumulator> res_in(static_cast<std::size_t>(nr)), res_out(static_cast<std::size_t>(nr));
  LockoutDetector lockout(opt.lockout_window);
  long long row_index = 0, gate_open_until = -1, sample_counter = 0;
  const double t_first = row.t;
  ReplayStep st;
  st.family.resize(opt.families.size());
  std::vector<FilterConfig> filters(opt.families.size());  // the same for every row
  for (std::size_t f = 0; f < opt.families.size(); ++f) {
    filters[f].family = opt.families[f];
    filters[f].params = ps.condition_params(opt.view - 1);
    filters[f].box = unicycle ? unicycle_velocity_box(ps.limits, l) : ps.limits.v;
    filters[f].activation_range = opt.activation_range;
  }
  for (bool first = true;; first = false, ++row_index) {
    if (!first) est.predict(prev.u1, prev.u2, row.t - prev.t);  // ZOH of the previous row's velocities
    ++rep.rows;
    rep.duration = row.t - t_first;
    st.t = row.t;
    const bool after_burn_in = row.t - t_first >= opt.burn_in;
    if (!after_burn_in) ++rep.burn_in_rows;
    // Range residuals against ground truth, before and after the bias model.
    const Mat2 R_true = row.truth ? rotation((*row.truth)(2)) : Mat2::Identity();  // for the ranges and the twin
    if (row.truth) {
      const RangeVector d_true = ranges(row.truth->head<2>(), R_true, layout);
      const RangeVector d_model =
          rep.calibrated ? biased_ranges(row.truth->head<2>(), R_true, layout, cfg.bias) : d_true;
      for (int k = 0; k < nr; ++k) {
        if (!std::isfinite(row.ranges(k))) continue;
        const auto uk = static_cast<std::size_t>(k);
        residual[uk].add(row.ranges(k) - d_true(k));
        if (rep.calibrated) {
          ResidualAccumulator& a = in_window(row.t, opt) ? res_in[uk] : res_out[uk];
          a.before.add(row.ranges(k) - d_true(k));
          a.after.add(row.ranges(k) - d_model(k));
        }
      }
    }
    const RangeVector& d = row.ranges;
    RangeMask valid(nr);
    for (int k = 0; k < nr; ++k) valid(k) = std::isfinite(d(k));
    // This row's variances from its std columns (blank: the configured one).
    row_variance.resize(0);
    if (opt.use_range_std && est.takes_row_variance() && row.range_std.size() == nr &&
        row.range_std.array().isFinite().any()) {
      row_variance.resize(nr);
      for (int k = 0; k < nr; ++k)
        row_variance(k) = std::isfinite(row.range_std(k))
                              ? row.range_std(k) * row.range_std(k)
                              : (cfg.pair_variance.size() > 0 ? cfg.pair_variance(k) : configured_variance);
    }
    st.innovation = d - biased_ranges(est.state().head<2>(), est.heading_rotation(), layout, cfg.bias);
    st.rejected = RangeMask::Constant(nr, false);
    st.recovered = false;
    const RangeMask measured = valid;
    const int measured_count = static_cast<int>(measured.count());
    if (opt.gate_sigma > 0.0 && row_index >= gate_open_until) {
      const int rejected = est.gate(d, valid, opt.gate_sigma, row_variance);
      if (lockout.add(measured_count, rejected, opt.lockout_fraction)) {
        LockoutEvent ev;
        ev.t = row.t;
        ev.rejected_fraction = lockout.fraction();
        if (row.truth) ev.error_before = (row.truth->head<2>() - est.state().head<2>()).norm();
        lockout.clear();
        if (opt.lockout_recovery == LockoutRecovery::reinit) {
          // Re-initialise from the ranges when their fix explains them far better than the estimate
          // (it has run away); otherwise the estimate fits the ranges about as well as any pose does
          // (the gate is too tight for the noise): inflate its covariance by the prior's instead.
          // A fix needs twice as many ranges as states to be worth more than the estimate.
          const RelState now = est.state();
          const auto fix =
              measured_count >= 6 ? relative_state_from_ranges(d, measured, layout, cfg.bias, &now) : std::nullopt;
          const double floor =
              std::sqrt(cfg.pair_variance.size() > 0 ? cfg.pair_variance.minCoeff() : configured_variance);
          if (fix && range_residual_rms(now, d, measured, layout, cfg.bias) >
                         3.0 * std::max(range_residual_rms(*fix, d, measured, layout, cfg.bias), floor)) {
            est.reset(*fix, P0);
            ev.reinitialised = true;
          } else {
            est.reset(now, est.covariance() + P0);
          }
          valid = measured;  // the gate stays open for a window
          gate_open_until = row_index + opt.lockout_window;
          st.recovered = true;
          st.innovation = d - biased_ranges(est.state(), layout, cfg.bias);
        }
        rep.lockouts.push_back(ev);
      }
    }
    for (int k = 0; k < nr; ++k) {
      PairReport& pr = rep.pairs[static_cast<std::size_t>(k)];
      if (!measured(k)) continue;
      ++pr.measured;
      if (d(k) < 0.0) ++pr.negative;
      if (!valid(k)) {
        st.rejected(k) = true;
        ++pr.rejected;
        ++rep.rejected;
        continue;
      }
      ++pr.used;
      if (after_burn_in) innovation[static_cast<std::size_t>(k)].add(st.innovation(k));
    }
    est.update(d, valid, row_variance);
    st.x_hat = est.state();
    st.P = est.covariance();
    st.truth = row.truth;
    st.pos_error = st.heading_error = st.nees = NAN;
    st.in_statistics = after_burn_in && row.truth.has_value();
    st.wrong_basin = false;
    if (row.truth) {
      st.pos_error = (row.truth->head<2>() - st.x_hat.head<2>()).norm();
      st.heading_error = wrap_angle((*row.truth)(2) - st.x_hat(2));
      st.nees = est.nees(*row.truth);
      st.wrong_basin = BasinTest(*row.truth, R_true, twin).wrong(st.x_hat.head<2>());
      if (st.recovered && !rep.lockouts.empty()) rep.lockouts.back().error_after = st.pos_error;
    }
    if (st.in_statistics) {
      all.add(st.pos_error, st.heading_error, st.nees);
      if (rep.calibrated)
        (in_window(row.t, opt) ? in_sample : out_of_sample).add(st.pos_error, st.heading_error, st.nees);
      err_quantiles.add(st.pos_error);
      err_square.add(st.pos_error * st.pos_error);
      rep.wrong_basin_steps += st.wrong_basin;
      if (sample_counter++ % rep.error_sample_stride == 0) {
        rep.error_sample.push_back(st.pos_error);
        if (rep.error_sample.size() > ReplayReport::kMaxErrorSample) {
          rep.error_sample_stride *= 2;
          std::size_t w = 0;
          for (std::size_t i = 0; i < rep.error_sample.size(); i += 2) rep.error_sample[w++] = rep.error_sample[i];
          rep.error_sample.resize(w);
        }
      }
      const double true_distance = row.truth->head<2>().norm(), estimated = st.x_hat.head<2>().norm();
      if (!(true_distance >= rep.closest_true)) {
        rep.closest_true = true_distance;
        rep.closest_estimated = estimated;
        rep.closest_t = row.t;
      }
      if (!(estimated >= rep.min_estimated)) rep.min_estimated = estimated;
    }

    // Open-loop analysis of each family at this estimate; for unicycles at the offset points, as the
    // simulator's filter (the estimate's offset point, the unicycle box, v ↦ (v, ω)).
    double min_range = INFINITY;
    for (int k = 0; k < nr; ++k)
      if (valid(k)) min_range = std::min(min_range, d(k));
    if (unicycle && after_burn_in) {
      lateral_speed.add(row.u1.v.y());
      forward_speed.add(row.u1.v.x());
    }
    const Vec2 p_hat = unicycle ? offset_relative_position(st.x_hat, l) : Vec2(st.x_hat.head<2>());
    for (std::size_t f = 0; f < opt.families.size(); ++f) {
      const FilterConfig& fc = filters[f];
      ReplayFamilyStep fs;
      if (row.vref1) {
        const FilterOutput fo = filter_velocity(fc, *row.vref1, p_hat, min_range, est.position_covariance());
        fs.v = fo.v;
        fs.active = fo.active;
        fs.infeasible = fo.active && !fo.feasible;
        fs.constraint_value = fo.constraint_value;
      } else {
        // The logged motion; a unicycle's offset point moves with (v, l ω) (its lateral velocity is 0).
        fs.v = unicycle ? uni_to_body_si({row.u1.v.x(), row.u1.omega}, l) : row.u1.v;
        ConditionParams<double> c = fc.params;
        if (fc.family == Family::thm6) {
          const ErrorMoments mom = moments_from_covariance(est.position_covariance());
          c.m1 = mom.m1;
          c.m2 = mom.m2;
        }
        fs.constraint_value = -family_halfplane<double>(fc.family, p_hat, c).slack(fs.v);
        fs.active = min_range < opt.activation_range;
      }
      if (fs.active && row.truth) {
        const Vec2 p = unicycle ? offset_relative_position(*row.truth, l) : Vec2(row.truth->head<2>());
        fs.true_violation = cor1_halfplane<double>(p, fc.params).slack(fs.v) < 0.0;  // (4.5) at the truth
      }
      if (unicycle) fs.unicycle = body_si_to_uni(fs.v, l);
      if (after_burn_in) {
        FamilyReport& fr = rep.families[f];
        fr.active_steps += fs.active;
        fr.infeasible_steps += fs.infeasible;
        fr.true_violation_steps += fs.true_violation;
        if (fs.active) fr.max_constraint_value = std::max(fr.max_constraint_value, fs.constraint_value);
        if (unicycle) {
          const double w = std::abs(fs.unicycle.omega);
          fr.turn_limited_steps += fs.active && w >= rep.turn_rate_limit * (1.0 - 1e-9);
          fr.reversal_steps += row.vref1 && row.vref1->x() > 0.0 && fs.unicycle.v < 0.0;
          fr.max_abs_omega = std::max(fr.max_abs_omega, w);
          fr.max_abs_forward = std::max(fr.max_abs_forward, std::abs(fs.unicycle.v));
        }
      }
      st.family[f] = fs;
    }
    if (sink) sink->step(st);
    prev = {row.t, row.u1, row.u2};
    if (!rows.next(row)) break;
  }

  for (int k = 0; k < nr; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    PairReport& pr = rep.pairs[uk];
    const RunningStats& in = innovation[uk];
    if (in.count() > 0) {
      pr.innovation_mean = in.mean();
      pr.innovation_rms = in.rms();
    }
    const RunningStats& r = residual[uk];
    if (r.count() > 0) {
      const double mean = r.mean(), ms = r.mean_square();
      pr.truth_residual_mean = mean;
      pr.truth_residual_std = std::sqrt(std::max(ms - mean * mean, 0.0));
    }
    pr.in_sample = res_in[uk].report();
    pr.out_of_sample = res_out[uk].report();
  }
  if (lateral_speed.count() > 0) {
    rep.lateral_speed_rms = lateral_speed.rms();
    rep.forward_speed_rms = forward_speed.rms();
    rep.lateral_velocity_suspect = rep.lateral_speed_rms > ReplayReport::kMaxLateralShare * rep.forward_speed_rms;
  }
  const AccuracyReport a = all.report();
  rep.truth_rows = a.rows;
  rep.in_sample = in_sample.report();
  rep.out_of_sample = out_of_sample.report();
  if (a.rows > 0) {
    rep.position_rmse = a.position_rmse;
    rep.heading_rmse = a.heading_rmse;
    rep.nees_mean = a.nees_mean;
    rep.nees_band_lo = a.nees_band_lo;
    rep.nees_band_hi = a.nees_band_hi;
    rep.error_max = all.err.max();
    rep.error_mean = all.err.mean();
    rep.error_mean_square = err_square.mean();
    rep.error_p50 = err_quantiles.quantile(0.50);
    rep.error_p95 = err_quantiles.quantile(0.95);
    rep.error_p99 = err_quantiles.quantile(0.99);
    rep.error_quantiles_exact = err_quantiles.exact();
  }
  return rep;
}

}  // namespace

std::optional<RelState> relative_state_from_ranges(const RangeVector& d, const RangeMask& valid,
                                                   const TagLayout& layout, const RangeBias& bias,
                                                   const RelState* near) {
  const int nr = layout.num_ranges();
  int used = 0;
  double mean = 0.0;
  for (int k = 0; k < nr; ++k)
    if (valid(k) && std::isfinite(d(k))) {
      ++used;
      mean += d(k);
    }
  if (used < 3) return std::nullopt;
  mean /= used;
  // Cost of x: the sum of squared range residuals with the bias model (3.6)–(3.7).
  auto residuals = [&](const RelState& x, RangeVector& r, RangeJacobian& H) {
    RangeVector dh;
    ranges_and_jacobian(x, layout, dh, H);
    bias.apply(dh, H);
    r = d - dh;
    double cost = 0.0;
    for (int k = 0; k < nr; ++k) {
      if (!(valid(k) && std::isfinite(d(k)))) {
        r(k) = 0.0;
        H.row(k).setZero();
      }
      cost += r(k) * r(k);
    }
    return cost;
  };
  std::vector<std::pair<double, RelState>> fits;  // (cost, pose) of every start
  constexpr int kBearings = 12, kHeadings = 8, kIterations = 30;
  RangeVector r, r_try;
  RangeJacobian H, H_try;
  for (int start = near ? -1 : 0; start < kBearings * kHeadings; ++start) {
    const int b = start / kHeadings, h = start % kHeadings;
    const double th = 2.0 * M_PI * b / kBearings, psi = wrap_angle(2.0 * M_PI * h / kHeadings);
    RelState x =
        start < 0 ? *near : RelState(std::max(mean, 0.05) * std::cos(th), std::max(mean, 0.05) * std::sin(th), psi);
    double cost = residuals(x, r, H), lambda = 1e-3;
    for (int it = 0; it < kIterations; ++it) {  // Levenberg–Marquardt
      const Mat3 JtJ = H.transpose() * H;
      const Vec3 g = H.transpose() * r;
      Mat3 A = JtJ;
      A.diagonal() += lambda * (JtJ.diagonal().array() + 1e-9).matrix();
      const Vec3 step = A.ldlt().solve(g);
      RelState x_try = x + step;
      x_try(2) = wrap_angle(x_try(2));
      const double c_try = residuals(x_try, r_try, H_try);
      if (c_try < cost) {
        x = x_try;
        cost = c_try;
        r = r_try;
        H = H_try;
        lambda = std::max(lambda * 0.3, 1e-9);
        if (step.norm() < 1e-9) break;
      } else {
        lambda *= 10.0;
      }
    }
    fits.emplace_back(cost, x);
  }
  // The smallest cost; among fits as good (a pose and its mirror twin have the same ranges), the
  // one nearest `near`.
  double best_cost = INFINITY;
  for (const auto& f : fits) best_cost = std::min(best_cost, f.first);
  std::optional<RelState> best;
  for (const auto& [cost, x] : fits) {
    if (!(cost <= best_cost * (1.0 + 1e-6) + 1e-12)) continue;
    if (!best || (near && (x.head<2>() - near->head<2>()).norm() < (best->head<2>() - near->head<2>()).norm()))
      best = x;
  }
  return best;
}

ReplayReport replay_log(UwbLogReader& log, const ParameterSet& ps, const ReplayOptions& opt, ReplayStepSink* sink) {
  return replay_rows(log, ps, opt, sink);
}

void ReplaySteps::reserve(std::size_t n) { fields_.reserve(n); }

void ReplaySteps::push_back(const ReplayStep& step) {
  const auto nr = static_cast<std::size_t>(step.innovation.size());
  if (fields_.empty()) {  // the first step sets the pairs and families (and the room the reserved steps need)
    num_ranges_ = static_cast<int>(nr);
    num_families_ = step.family.size();
    innovation_.reserve(fields_.capacity() * nr);
    rejected_.reserve(fields_.capacity() * nr);
    family_.reserve(fields_.capacity() * num_families_);
  }
  if (step.innovation.size() != num_ranges_ || step.rejected.size() != num_ranges_ ||
      step.family.size() != num_families_)
    throw std::invalid_argument(fmt::format("ReplaySteps: a step of {} pairs and {} families among steps of {} and {}",
                                            nr, step.family.size(), num_ranges_, num_families_));
  fields_.push_back(step);
  innovation_.insert(innovation_.end(), step.innovation.data(), step.innovation.data() + nr);
  rejected_.insert(rejected_.end(), step.rejected.data(), step.rejected.data() + nr);
  family_.insert(family_.end(), step.family.begin(), step.family.end());
}

void ReplaySteps::get(std::size_t i, ReplayStep& step) const {
  static_cast<ReplayStepFields&>(step) = fields_[i];
  const std::size_t at = i * static_cast<std::size_t>(num_ranges_);
  step.innovation = Eigen::Map<const Eigen::VectorXd>(innovation_.data() + at, num_ranges_);
  step.rejected.resize(num_ranges_);
  for (int k = 0; k < num_ranges_; ++k) step.rejected(k) = rejected_[at + static_cast<std::size_t>(k)] != 0;
  step.family.resize(num_families_);
  for (std::size_t f = 0; f < num_families_; ++f) step.family[f] = family_[i * num_families_ + f];
}

ReplayResult replay_log(const UwbLog& log, const ParameterSet& ps, const ReplayOptions& opt) {
  struct Collector final : ReplayStepSink {
    ReplaySteps steps;
    void step(const ReplayStep& s) override { steps.push_back(s); }
  } collector;
  collector.steps.reserve(log.rows.size());
  MemoryRows rows(log);
  ReplayResult out;
  out.report = replay_rows(rows, ps, opt, &collector);
  out.steps = std::move(collector.steps);
  return out;
}

std::string set_replay_estimator(ReplayOptions& ro, const UwbLogHeader& header, int num_ranges,
                                 const ReplayEstimatorChoice& choice) {
  // Each setting from the caller (`ekf` entries, then Q, V, P0, beta), else the log's `# ekf:` line (validated
  // there) over the thesis's defaults, else the recommended continuous-time estimator.
  EstimatorSpec given =
      choice.ekf.empty() ? EstimatorSpec{} : parse_uwb_log_ekf_entries(choice.ekf, "--ekf", num_ranges);
  if (choice.Q) given.Q = Eigen::Matrix<double, 6, 1>::Constant(*choice.Q);
  if (choice.V) given.V = *choice.V;
  if (choice.P0) given.P0 = Vec3::Constant(*choice.P0);
  if (choice.beta) given.beta = *choice.beta;
  ro.ekf = header.has_ekf ? EkfConfig::thesis() : recommended_log_estimator();
  const EstimatorSpec spec = header.ekf.overridden_by(given);
  if (const char* bad = spec.check_keys(ro.ekf.process_noise)) throw InputError("--ekf", "", bad);
  if (const char* bad = spec.check_bias(num_ranges)) throw InputError("--ekf", "bias", std::string("expected ") + bad);
  apply_estimator_spec(spec, num_ranges, ro.ekf, ro.P0);
  return std::string(header.has_ekf ? "the log's '# ekf:' line" : "the recommended continuous-time estimator") +
         (given.empty() ? "" : ", with the caller's options");
}

double replay_unicycle_offset(const std::optional<double>& option, const UwbLogHeader& header,
                              const std::string& option_name) {
  if (option && !(std::isfinite(*option) && *option > 0.0))
    throw InputError(option_name, "",
                     fmt::format("expected the offset l > 0 (m) of the point a unicycle steers, got {}", *option));
  return option ? *option : header.unicycle_offset.value_or(0.0);
}

std::string replay_parameter_file(const std::string& log_path, const std::string& params, const std::string& option) {
  if (!params.empty()) return params;
  const std::string ref = uwb_log_params_file(log_path);
  if (ref.empty())
    throw InputError(log_path, "params", "expected " + option + " PARAMS.yaml (the log has no '# params:' line)");
  const std::filesystem::path p = std::filesystem::path(ref).is_absolute()
                                      ? std::filesystem::path(ref)
                                      : std::filesystem::path(log_path).parent_path() / ref;
  return p.lexically_normal().string();
}

}  // namespace relsafe
