#include "estimator_fields.hpp"

#include <fmt/format.h>

namespace relsafe::detail {
namespace {

double checked(const Field& f, const char* (*check)(double)) {
  const double v = f.number();
  if (const char* bad = check(v)) f.fail(bad);
  return v;
}

/// A number (for every entry) or a list of `n` numbers, each checked.
std::vector<double> number_or_list(const Field& f, std::size_t n, const char* (*check)(double),
                                   const std::string& what) {
  std::vector<double> out;
  if (f.present() && f.node.IsSequence()) {
    if (f.node.size() != n) f.fail(what);
    for (std::size_t i = 0; i < n; ++i) out.push_back(checked(f.at(i), check));
  } else {
    out.assign(n, checked(f, check));
  }
  return out;
}

template <class Enum>
Enum word(const Field& f, std::optional<Enum> (*from)(std::string_view), const char* names) {
  const auto e = from(f.string());
  if (!e) f.fail(std::string("one of ") + names);
  return *e;
}

}  // namespace

EstimatorSpec read_estimator_options(const Field& e, int num_ranges, bool legacy_Q_given) {
  EstimatorSpec s;
  if (const Field p = e.child("prediction"); p.present())
    s.prediction = word(p, &ekf_prediction_from_name, kPredictionNames);
  if (const Field u = e.child("update"); u.present()) s.update = word(u, &ekf_update_from_name, kUpdateNames);
  if (const Field c = e.child("common_mode"); c.present()) s.common_mode = checked(c, &check_nonnegative_variance);
  if (const Field pn = e.child("process_noise"); pn.present()) {
    pn.require_map();
    s.process_noise = word(pn.child("kind"), &process_noise_from_name, kProcessNoiseNames);
    if (*s.process_noise == ProcessNoise::per_step) {
      pn.allow_keys({"kind", "Q"});
      if (const Field q = pn.child("Q"); q.present()) {
        if (legacy_Q_given) q.fail("Q given once (estimator.Q is set too)");
        const auto d = number_or_list(q, 6, &check_nonnegative_variance, "a number (times I6) or a list of 6 numbers");
        s.Q = Eigen::Matrix<double, 6, 1>(d.data());
      }
    } else {
      pn.allow_keys({"kind", "linear", "angular"});
      if (legacy_Q_given)
        pn.child("kind").fail("per_step when estimator.Q is set (continuous takes linear and angular)");
      for (const char* key : {"linear", "angular"}) {
        const Field d = pn.child(key);
        if (!d.present()) continue;
        const auto q =
            number_or_list(d, 2, &check_nonnegative_variance, "a density (both robots) or a list [robot 1, robot 2]");
        (key[0] == 'l' ? s.linear : s.angular) = std::array<double, 2>{q[0], q[1]};
      }
    }
  }
  if (const Field b = e.child("bias"); b.present()) {
    b.require_map();
    s.bias = word(b.child("kind"), &range_bias_from_name, kBiasNames);
    const std::string per_pair =
        fmt::format("a number (every pair) or a list of {} (one per pair, layout order)", num_ranges);
    auto list = [&](const char* key, const char* (*check)(double)) {
      return number_or_list(b.child(key), static_cast<std::size_t>(num_ranges), check, per_pair);
    };
    switch (*s.bias) {
      case RangeBias::Kind::none: b.allow_keys({"kind"}); break;
      case RangeBias::Kind::constant:
        b.allow_keys({"kind", "offset"});
        s.bias_offset = list("offset", &check_bias_offset);
        break;
      case RangeBias::Kind::affine:
        b.allow_keys({"kind", "offset", "slope"});
        s.bias_offset = list("offset", &check_bias_offset);
        s.bias_slope = list("slope", &check_bias_slope);
        break;
    }
  }
  return s;
}

}  // namespace relsafe::detail
