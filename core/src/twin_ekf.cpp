#include "relsafe/core/twin_ekf.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <numbers>

#include "relsafe/core/ldlt3.hpp"

namespace relsafe {
namespace {

RelativeEkf twin_member(const TagLayout& layout, const EkfConfig& ekf, const TwinStructure& ts, const RelState& x,
                        const Mat3& P) {
  if (!ts.exists()) return RelativeEkf(layout, ekf, x, P);
  const Mat3 J = J_mirror_twin_x(x, ts);
  return RelativeEkf(layout, ekf, mirror_twin(x, ts), J * P * J.transpose());
}

}  // namespace

TwinEkf::TwinEkf(const TagLayout& layout, const EkfConfig& ekf, const TwinEkfConfig& cfg, const RelState& x0,
                 const Mat3& P0)
    : ts_(twin_structure(layout)), cfg_(cfg),
      ekf_(ekf), h_{RelativeEkf(layout, ekf, x0, P0), twin_member(layout, ekf, ts_, x0, P0)} {
  if (ts_.exists()) {
    count_ = 2;
    const double w1 = std::clamp(cfg_.prior_twin_weight, cfg_.weight_floor, 1.0 - cfg_.weight_floor);
    w_ = {1.0 - w1, w1};
  }
  refresh_output();
}

double TwinEkf::motion_evidence(const RelState& x, const Twist2& u_self_meas, const Twist2& u_other_meas,
                                double Ts) const {
  if (count_ < 2) return 0.0;
  // f(x, u) = G(x) u (3.4) is linear in u = [v1; ω1; v2; ω2], G = J_relative_dynamics_w. The mirror of the
  // majority's prediction and the minority's prediction differ by Ts·D ũ, D = G(x') − J G(x), and the
  // velocity noise of the step moves them by Ts·D w, w ~ N(0, Q_step): m does not depend on Ts for the
  // per-step Q, and Q_step = Q_c/Ts for white noise of density Q_c.
  const Mat36 D = J_relative_dynamics_w(mirror_twin(x, ts_)) - J_mirror_twin_x(x, ts_) * J_relative_dynamics_w(x);
  Eigen::Matrix<double, 6, 1> u;
  u << u_self_meas.v, u_self_meas.omega, u_other_meas.v, u_other_meas.omega;
  const Vec3 delta = D * u;
  Mat3 Sigma = D * ekf_.step_velocity_noise(Ts) * D.transpose();
  const double tr = Sigma.trace();
  if (!(tr > 0.0)) return delta.squaredNorm() > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
  // Pseudo-inverse through a small ridge: directions where the noise cannot act (mirror-symmetric ones)
  // carry no δ either.
  Sigma.diagonal().array() += 1e-12 * tr;
  return delta.dot(ldlt_solve3(Sigma, delta));
}

void TwinEkf::predict(const Twist2& u_self_meas, const Twist2& u_other_meas, double Ts) {
  motion_evidence_ = motion_evidence(h_[static_cast<std::size_t>(dominant())].state(), u_self_meas, u_other_meas, Ts);
  for (int i = 0; i < count_; ++i) h_[static_cast<std::size_t>(i)].predict(u_self_meas, u_other_meas, Ts);
  refresh_output();
}

void TwinEkf::predict(const StepTwist& self_meas, const StepTwist& other_meas, double Ts) {
  motion_evidence_ = motion_evidence(h_[static_cast<std::size_t>(dominant())].state(), self_meas.u, other_meas.u, Ts);
  for (int i = 0; i < count_; ++i) h_[static_cast<std::size_t>(i)].predict(self_meas, other_meas, Ts);
  refresh_output();
}

TwinUpdateInfo TwinEkf::update(const RangeVector& d, const RangeMask& valid) {
  TwinUpdateInfo info;
  const int before = dominant();
  std::array<double, kMaxHypotheses> nis{};
  for (int i = 0; i < count_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const EkfUpdateInfo u = h_[k].update(d, valid);
    info.used = u.used;
    nis[k] = u.nis;
    if (u.used > 0) info.log_likelihood[k] = -0.5 * (u.nis + u.log_det_S + u.used * std::log(2.0 * std::numbers::pi));
  }
  if (info.used > 0 && cfg_.nis_window > 0) {
    // Running mean of NIS/m of the heavier hypothesis: how much larger the innovations are than S says.
    const double r = nis[static_cast<std::size_t>(before)] / info.used;
    if (std::isfinite(r)) {
      ++nis_updates_;
      // Warm-up: the mean of the updates so far, then the EWMA over the window (TwinEkfConfig::nis_warmup).
      const double a = cfg_.nis_warmup ? std::max(1.0 / cfg_.nis_window, 1.0 / nis_updates_) : 1.0 / cfg_.nis_window;
      nis_ratio_ = (1.0 - a) * nis_ratio_ + a * r;
    }
  }
  info.likelihood_scale = cfg_.nis_window > 0 ? std::max(1.0, nis_ratio_) : 1.0;
  info.motion_evidence = motion_evidence_;
  info.counted = count_ == 2 && info.used > 0 && motion_evidence_ >= cfg_.motion_gate;
  motion_evidence_ = 0.0;
  if (info.counted) {
    // Bayes in log form with the tempered likelihood e^{ℓ_i / scale}, then the floor.
    const double a = std::log(w_[0]) + info.log_likelihood[0] / info.likelihood_scale;
    const double b = std::log(w_[1]) + info.log_likelihood[1] / info.likelihood_scale;
    const double m = std::max(a, b);
    double w0 = std::exp(a - m), w1 = std::exp(b - m);
    const double s = w0 + w1;
    w0 /= s;
    w1 /= s;
    if (!(w0 >= cfg_.weight_floor)) w0 = cfg_.weight_floor;  // also catches a NaN likelihood
    if (!(w1 >= cfg_.weight_floor)) w1 = cfg_.weight_floor;
    const double t = w0 + w1;
    w_ = {w0 / t, w1 / t};
    info.switched = dominant() != before;
    switches_ += info.switched ? 1 : 0;
    counted_since_switch_ = info.switched ? 0 : counted_since_switch_ + 1;
  }
  // Until released, the two EKFs run independently (hypothesis 0 is the plain EKF); then the minority
  // follows the mirror of the dominant (or is re-seeded when it collapsed).
  if (count_ == 2 && info.used > 0)
    info.reseeded = cfg_.mirror_minority && released() ? mirror_minority() : (cfg_.reseed && maybe_reseed());
  info.released = released();
  refresh_output();
  return info;
}

bool TwinEkf::maybe_reseed() {
  if (!resolved()) return false;
  const int d = dominant(), m = 1 - d;
  const RelativeEkf& dom = h_[static_cast<std::size_t>(d)];
  const Vec2 p_m = h_[static_cast<std::size_t>(m)].state().head<2>();
  const RelState twin_d = mirror_twin(dom.state(), ts_);
  if ((p_m - dom.state().head<2>()).squaredNorm() > (p_m - twin_d.head<2>()).squaredNorm()) return false;
  if ((twin_d.head<2>() - dom.state().head<2>()).squaredNorm() == 0.0) return false;  // on the mirror line
  const Mat3 J = J_mirror_twin_x(dom.state(), ts_);
  h_[static_cast<std::size_t>(m)] = RelativeEkf(dom.layout(), ekf_, twin_d, J * dom.covariance() * J.transpose());
  ++reseeds_;
  return true;
}

bool TwinEkf::mirror_minority() {
  const int d = dominant(), m = 1 - d;
  const RelativeEkf& dom = h_[static_cast<std::size_t>(d)];
  const Mat3 J = J_mirror_twin_x(dom.state(), ts_);
  h_[static_cast<std::size_t>(m)] =
      RelativeEkf(dom.layout(), ekf_, mirror_twin(dom.state(), ts_), J * dom.covariance() * J.transpose());
  return true;
}

int TwinEkf::hypotheses_above(double weight) const {
  int n = 0;
  for (int i = 0; i < count_; ++i) n += (w_[static_cast<std::size_t>(i)] >= weight || i == dominant()) ? 1 : 0;
  return n;
}

void TwinEkf::refresh_output() {
  const int d = dominant();
  const RelativeEkf& dom = h_[static_cast<std::size_t>(d)];
  if (count_ == 1 || resolved()) {
    x_out_ = dom.state();
    P_out_ = dom.covariance();
    return;
  }
  // Moment-matched mixture, headings unwrapped about the dominant's.
  const double psi0 = dom.state()(2);
  std::array<RelState, kMaxHypotheses> xs;
  RelState mean = RelState::Zero();
  for (int i = 0; i < count_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    xs[k] = h_[k].state();
    xs[k](2) = psi0 + wrap_angle(xs[k](2) - psi0);
    mean += w_[k] * xs[k];
  }
  Mat3 P = Mat3::Zero();
  for (int i = 0; i < count_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const RelState dx = xs[k] - mean;
    P += w_[k] * (h_[k].covariance() + dx * dx.transpose());
  }
  mean(2) = wrap_angle(mean(2));
  x_out_ = mean;
  P_out_ = 0.5 * (P + P.transpose());
}

double TwinEkf::nees(const RelState& truth) const {
  RelState e = truth - x_out_;
  e(2) = wrap_angle(e(2));
  return e.dot(ldlt_solve3(P_out_, e));
}

}  // namespace relsafe
