#include "relsafe/sim/estimator_options.hpp"

#include <cmath>

namespace relsafe {

const char* ekf_prediction_name(EkfPrediction p) {
  return p == EkfPrediction::exact_se2 ? "exact_se2" : "euler_thesis";
}
const char* process_noise_name(ProcessNoise p) { return p == ProcessNoise::continuous ? "continuous" : "per_step"; }
const char* ekf_update_name(EkfUpdate u) { return u == EkfUpdate::sequential ? "sequential" : "joint"; }
const char* range_bias_name(RangeBias::Kind k) {
  switch (k) {
    case RangeBias::Kind::none: return "none";
    case RangeBias::Kind::constant: return "constant";
    case RangeBias::Kind::affine: return "affine";
  }
  return "none";
}

std::optional<EkfPrediction> ekf_prediction_from_name(std::string_view n) {
  if (n == "euler_thesis") return EkfPrediction::euler_thesis;
  if (n == "exact_se2") return EkfPrediction::exact_se2;
  return std::nullopt;
}
std::optional<ProcessNoise> process_noise_from_name(std::string_view n) {
  if (n == "per_step") return ProcessNoise::per_step;
  if (n == "continuous") return ProcessNoise::continuous;
  return std::nullopt;
}
std::optional<EkfUpdate> ekf_update_from_name(std::string_view n) {
  if (n == "joint") return EkfUpdate::joint;
  if (n == "sequential") return EkfUpdate::sequential;
  return std::nullopt;
}
std::optional<RangeBias::Kind> range_bias_from_name(std::string_view n) {
  if (n == "none") return RangeBias::Kind::none;
  if (n == "constant") return RangeBias::Kind::constant;
  if (n == "affine") return RangeBias::Kind::affine;
  return std::nullopt;
}

const char* check_variance(double v) {
  return std::isfinite(v) && v > 0.0 && v <= kMaxEstimatorVariance ? nullptr : "a finite number > 0 (at most 1e6)";
}
const char* check_nonnegative_variance(double v) {
  return std::isfinite(v) && v >= 0.0 && v <= kMaxEstimatorVariance ? nullptr : "a finite number >= 0 (at most 1e6)";
}
const char* check_beta(double v) { return check_nonnegative_variance(v); }
const char* check_bias_offset(double v) {
  return std::isfinite(v) && std::abs(v) <= kMaxBiasOffset ? nullptr : "an offset in m from -1000 to 1000";
}
const char* check_bias_slope(double v) {
  return std::isfinite(v) && v > -1.0 && v <= kMaxBiasSlope ? nullptr : "a slope > -1 and <= 1000";
}

bool EstimatorSpec::empty() const {
  return !prediction && !process_noise && !Q && !linear && !angular && !V && !common_mode && !update && !bias &&
         bias_offset.empty() && bias_slope.empty() && !P0 && !beta;
}

EstimatorSpec EstimatorSpec::overridden_by(const EstimatorSpec& o) const {
  EstimatorSpec s = *this;
  auto take = [](auto& mine, const auto& theirs) {
    if (theirs) mine = theirs;
  };
  take(s.prediction, o.prediction);
  take(s.process_noise, o.process_noise);
  take(s.Q, o.Q);
  take(s.linear, o.linear);
  take(s.angular, o.angular);
  take(s.V, o.V);
  take(s.common_mode, o.common_mode);
  take(s.update, o.update);
  if (o.bias) {
    s.bias = o.bias;
    s.bias_offset = o.bias_offset;
    s.bias_slope = o.bias_slope;
  }
  take(s.P0, o.P0);
  take(s.beta, o.beta);
  return s;
}

const char* EstimatorSpec::check_keys(ProcessNoise effective) const {
  const ProcessNoise noise = process_noise.value_or(effective);
  if (noise == ProcessNoise::per_step && (linear || angular))
    return "expected the densities linear and angular only with process_noise continuous (per_step takes Q)";
  if (noise == ProcessNoise::continuous && Q)
    return "expected Q only with process_noise per_step (continuous takes the densities linear and angular)";
  return nullptr;
}

const char* EstimatorSpec::check_bias(int num_ranges) const {
  const RangeBias::Kind k = bias.value_or(RangeBias::Kind::none);
  auto fits = [&](const std::vector<double>& v) { return v.size() == 1 || static_cast<int>(v.size()) == num_ranges; };
  if (k == RangeBias::Kind::none)
    return bias_offset.empty() && bias_slope.empty()
               ? nullptr
               : "no bias offsets or slopes unless the bias is constant or affine";
  if (!fits(bias_offset)) return "one bias offset for every pair, or one per range pair (layout order)";
  if (k == RangeBias::Kind::constant && !bias_slope.empty()) return "no bias slope for a constant bias";
  if (k == RangeBias::Kind::affine && !fits(bias_slope))
    return "one bias slope for every pair, or one per range pair (layout order)";
  return nullptr;
}

void apply_estimator_spec(const EstimatorSpec& s, int num_ranges, EkfConfig& cfg, Mat3& P0) {
  if (s.prediction) cfg.prediction = *s.prediction;
  if (s.process_noise) cfg.process_noise = *s.process_noise;
  if (s.Q) cfg.Q = s.Q->asDiagonal();
  for (int i = 0; i < 2; ++i) {
    if (s.linear) cfg.noise_density[static_cast<std::size_t>(i)].linear = (*s.linear)[static_cast<std::size_t>(i)];
    if (s.angular) cfg.noise_density[static_cast<std::size_t>(i)].angular = (*s.angular)[static_cast<std::size_t>(i)];
  }
  if (s.V) cfg.range_variance = *s.V;
  if (s.common_mode) cfg.common_mode_variance = *s.common_mode;
  if (s.update) cfg.update = *s.update;
  if (s.bias) {
    auto per_pair = [&](const std::vector<double>& v) {
      RangeVector out(num_ranges);
      for (int k = 0; k < num_ranges; ++k) out(k) = v.size() == 1 ? v[0] : v[static_cast<std::size_t>(k)];
      return out;
    };
    switch (*s.bias) {
      case RangeBias::Kind::none: cfg.bias = RangeBias::none(); break;
      case RangeBias::Kind::constant: cfg.bias = RangeBias::constant(per_pair(s.bias_offset)); break;
      case RangeBias::Kind::affine:
        cfg.bias = RangeBias::affine(per_pair(s.bias_offset), per_pair(s.bias_slope));
        break;
    }
  }
  if (s.P0) P0 = s.P0->asDiagonal();
  if (s.beta) cfg.beta = *s.beta;
}

EkfConfig recommended_log_estimator() { return EkfConfig::continuous_time(EkfConfig{}.noise_density); }

EstimatorSpec estimator_spec_of(const EkfConfig& cfg, const Mat3& P0) {
  EstimatorSpec s;
  s.prediction = cfg.prediction;
  s.process_noise = cfg.process_noise;
  if (cfg.process_noise == ProcessNoise::per_step) {
    s.Q = cfg.Q.diagonal();
  } else {
    s.linear = std::array<double, 2>{cfg.noise_density[0].linear, cfg.noise_density[1].linear};
    s.angular = std::array<double, 2>{cfg.noise_density[0].angular, cfg.noise_density[1].angular};
  }
  s.V = cfg.range_variance;
  s.common_mode = cfg.common_mode_variance;
  s.update = cfg.update;
  s.bias = cfg.bias.kind;
  if (cfg.bias.kind != RangeBias::Kind::none)
    s.bias_offset.assign(cfg.bias.offset.data(), cfg.bias.offset.data() + cfg.bias.offset.size());
  if (cfg.bias.kind == RangeBias::Kind::affine)
    s.bias_slope.assign(cfg.bias.slope.data(), cfg.bias.slope.data() + cfg.bias.slope.size());
  s.P0 = P0.diagonal();
  s.beta = cfg.beta;
  return s;
}

}  // namespace relsafe
