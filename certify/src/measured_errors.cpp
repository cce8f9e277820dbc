#include "relsafe/certify/measured_errors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "relsafe/certify/feasibility.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/statistics.hpp"

namespace relsafe::certify {
namespace {

/// z with Φ(z) = p, by bisection on the normal CDF ½ erfc(−z/√2).
double normal_quantile(double p) {
  double lo = -40.0, hi = 40.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// The sample autocorrelation of x at `lag`.
double autocorrelation(const std::vector<double>& x, std::size_t lag) {
  const std::size_t n = x.size();
  if (lag >= n) return 0.0;
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(n);
  double c0 = 0.0, c = 0.0;
  for (std::size_t i = 0; i < n; ++i) c0 += (x[i] - mean) * (x[i] - mean);
  for (std::size_t i = 0; i + lag < n; ++i) c += (x[i] - mean) * (x[i + lag] - mean);
  return c0 > 0.0 ? c / c0 : 0.0;
}

const nlohmann::json& member(const nlohmann::json& j, const char* key, const std::string& source,
                             const std::string& path) {
  if (!j.is_object() || !j.contains(key))
    throw InputError(source, path + key, "expected this entry of a relsafe replay.json (relsafe replay writes it)");
  return j.at(key);
}

double number(const nlohmann::json& j, const char* key, const std::string& source, const std::string& path) {
  const nlohmann::json& v = member(j, key, source, path);
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    throw InputError(source, path + key, "expected a finite number");
  return v.get<double>();
}

MeasuredErrors view_errors(const nlohmann::json& v, const std::string& source, const std::string& path,
                           const MeasuredErrorOptions& opt) {
  MeasuredErrors m;
  m.quantile = opt.quantile;
  m.confidence = opt.confidence;
  m.view = static_cast<int>(number(v, "view", source, path));
  if (m.view != 1 && m.view != 2) throw InputError(source, path + "view", "expected 1 or 2");
  m.rows = static_cast<long long>(number(v, "ground_truth_rows", source, path));
  const nlohmann::json& es = member(v, "error_sample", source, path);
  m.sample_stride = static_cast<long long>(number(es, "stride_rows", source, path + "error_sample."));
  const nlohmann::json& values = member(es, "values", source, path + "error_sample.");
  if (!values.is_array()) throw InputError(source, path + "error_sample.values", "expected a list of numbers");
  std::vector<double> x;
  for (const auto& e : values) {
    if (!e.is_number() || !(e.get<double>() >= 0.0) || !std::isfinite(e.get<double>()))
      throw InputError(source, path + "error_sample.values", "expected finite errors >= 0");
    x.push_back(e.get<double>());
  }
  m.sample = static_cast<long long>(x.size());
  if (x.empty())
    throw InputError(source, path + "error_sample.values", "expected errors: replay a log with ground truth");
  m.lag1_autocorrelation = autocorrelation(x, 1);
  // The first lag whose autocorrelation is down to the threshold, or to 2/√n (the noise of the estimate
  // for independent values, below which a lag cannot be told from independence).
  const double threshold = std::max(opt.max_autocorrelation, 2.0 / std::sqrt(static_cast<double>(x.size())));
  std::size_t lag = 1;
  while (lag < x.size() / 2 && autocorrelation(x, lag) > threshold) ++lag;
  m.thinning_lag = static_cast<long long>(lag);
  std::vector<double> t;
  for (std::size_t i = 0; i < x.size(); i += lag) t.push_back(x[i]);
  m.n = static_cast<long long>(t.size());
  RunningStats e1, e2;
  for (double v1 : t) {
    e1.add(v1);
    e2.add(v1 * v1);
  }
  const double z = normal_quantile(opt.confidence), nn = static_cast<double>(m.n);
  auto upper = [&](const RunningStats& s) {
    const double var = m.n > 1 ? std::max(s.mean_square() - s.mean() * s.mean(), 0.0) * nn / (nn - 1.0) : 0.0;
    return s.mean() + z * std::sqrt(var / nn);
  };
  m.m1 = e1.mean();
  m.m2 = e2.mean();
  m.m1_upper = upper(e1);
  m.m2_upper = upper(e2);
  std::sort(t.begin(), t.end());
  m.gamma_empirical = quantile(t, opt.quantile);
  m.min_values_for_bound = static_cast<long long>(std::ceil(std::log(1.0 - opt.confidence) / std::log(opt.quantile)));
  const long long k = binomial_order_statistic_rank(m.n, opt.quantile, opt.confidence);
  if (k <= m.n) {
    m.order_k = k;
    m.gamma_upper = t[static_cast<std::size_t>(k - 1)];
  }
  return m;
}

}  // namespace

long long binomial_order_statistic_rank(long long n, double q, double confidence) {
  // P(B < k) = Σ_{i<k} C(n,i) qⁱ(1−q)ⁿ⁻ⁱ, the terms in log space.
  double cdf = 0.0;
  const double lq = std::log(q), lp = std::log1p(-q);
  for (long long i = 0; i <= n; ++i) {
    const double log_term = std::lgamma(static_cast<double>(n) + 1.0) - std::lgamma(static_cast<double>(i) + 1.0) -
                            std::lgamma(static_cast<double>(n - i) + 1.0) + static_cast<double>(i) * lq +
                            static_cast<double>(n - i) * lp;
    cdf += std::exp(log_term);
    if (cdf >= confidence) return i + 1;  // P(B < i + 1) = P(B ≤ i)
  }
  return n + 1;
}

std::vector<MeasuredErrors> measured_errors_from_replay(const nlohmann::json& replay, const std::string& source,
                                                        const MeasuredErrorOptions& opt) {
  if (!replay.is_object() || replay.value("command", "") != "replay")
    throw InputError(source, "command", "expected a replay.json written by relsafe replay");
  const nlohmann::json& views = member(replay, "views", source, "");
  if (!views.is_array() || views.empty()) throw InputError(source, "views", "expected a list of views");
  std::vector<MeasuredErrors> out;
  for (std::size_t i = 0; i < views.size(); ++i)
    out.push_back(view_errors(views[i], source, fmt::format("views[{}].", i), opt));
  return out;
}

ParameterSet with_measured_errors(const ParameterSet& ps, const std::vector<MeasuredErrors>& m,
                                  const std::string& source) {
  ParameterSet out = ps;
  double m1 = 0.0, m2 = 0.0;
  for (const MeasuredErrors& v : m) {
    if (v.order_k == 0)
      throw InputError(
          source, fmt::format("views[{}].error_sample", v.view - 1),
          fmt::format("expected at least {} nearly independent errors for a {:g} % bound on the {:g}-quantile "
                      "(the sample thins to {}): replay a longer log, or lower --quantile",
                      v.min_values_for_bound, 100.0 * v.confidence, v.quantile, v.n));
    out.gamma[static_cast<std::size_t>(v.view - 1)] = v.gamma_upper;
    m1 = std::max(m1, v.m1_upper);
    m2 = std::max(m2, v.m2_upper);
  }
  out.m1 = m1;
  out.m2 = m2;
  out.name = ps.name + " (measured errors)";
  return out;
}

MeasuredErrorReport report_measured_errors(const ParameterSet& original, const std::vector<MeasuredErrors>& m,
                                           const std::string& source, const MeasuredErrorOptions& opt) {
  MeasuredErrorReport r;
  r.source = source;
  r.options = opt;
  r.views = m;
  const ParameterSet measured = with_measured_errors(original, m, source);
  for (const MeasuredErrors& v : m) {
    const double set_gamma = original.gamma[static_cast<std::size_t>(v.view - 1)];
    r.sentences.push_back(fmt::format(
        "Robot {}: the measured gamma (the {:g}-quantile of |e|, at most {:.4g} m with confidence {:g} %, from {} nearly "
        "independent errors) {} the set's gamma {:.4g} m.",
        v.view, v.quantile, v.gamma_upper, 100.0 * v.confidence, v.n,
        v.gamma_upper > set_gamma ? "exceeds" : "is within", set_gamma));
    for (Family f : {Family::prop1, Family::prop2, Family::thm6}) {
      const FeasibilityRegion reg = analyze_qp_feasibility(f, measured, v.view);
      MeasuredErrorFinding fd;
      fd.family = f;
      fd.robot = v.view;
      fd.infeasible_radius = reg.infeasible_radius_worst;
      fd.two_R = reg.two_R;
      fd.cannot_keep_2R = reg.infeasible_radius_worst > reg.two_R;
      r.findings.push_back(fd);
      if (fd.cannot_keep_2R)
        r.sentences.push_back(
            fmt::format("With the errors you measured, {} cannot keep 2R: its QP has no admissible input "
                        "below {:.3f} m (robot {}, 2R = {:.3f} m).",
                        family_name(f), fd.infeasible_radius, v.view, fd.two_R));
      else
        r.sentences.push_back(
            fmt::format("With the errors you measured, {} keeps a feasible QP down to 2R = {:.3f} m "
                        "(infeasible only below {:.3f} m; robot {}).",
                        family_name(f), fd.two_R, fd.infeasible_radius, v.view));
    }
  }
  return r;
}

nlohmann::json to_json(const MeasuredErrorReport& r) {
  nlohmann::json views = nlohmann::json::array();
  for (const MeasuredErrors& v : r.views)
    views.push_back({{"view", v.view},
                     {"rows", v.rows},
                     {"error_sample", {{"values", v.sample}, {"stride_rows", v.sample_stride}}},
                     {"lag1_autocorrelation", v.lag1_autocorrelation},
                     {"thinning_lag", v.thinning_lag},
                     {"n", v.n},
                     {"gamma",
                      {{"quantile", v.quantile},
                       {"empirical", v.gamma_empirical},
                       {"order_statistic_k", v.order_k},
                       {"upper_bound", v.gamma_upper},
                       {"min_values_for_bound", v.min_values_for_bound}}},
                     {"m1", {{"mean", v.m1}, {"upper_bound", v.m1_upper}}},
                     {"m2", {{"mean", v.m2}, {"upper_bound", v.m2_upper}}}});
  nlohmann::json findings = nlohmann::json::array();
  for (const auto& f : r.findings)
    findings.push_back({{"family", family_name(f.family)},
                        {"robot", f.robot},
                        {"infeasible_radius", f.infeasible_radius},
                        {"two_R", f.two_R},
                        {"cannot_keep_2R", f.cannot_keep_2R}});
  return {
      {"source", r.source},
      {"confidence", r.options.confidence},
      {"quantile", r.options.quantile},
      {"gamma_method",
       "binomial order-statistic bound: X_(k) with the smallest k such that P(Binomial(n, q) < k) >= confidence, over the "
       "error sample thinned to every thinning_lag-th value (the first lag where its autocorrelation is at most max(" +
           fmt::format("{:g}", r.options.max_autocorrelation) +
           ", 2/sqrt(values))), the thinned values taken as independent"},
      {"moments_method",
       "one-sided upper confidence limits mean + z * s / sqrt(n) (central limit theorem) over the same thinned values"},
      {"views", views},
      {"findings", findings},
      {"statements", r.sentences}};
}

std::string to_markdown(const MeasuredErrorReport& r) {
  std::string md = fmt::format(
      "\n## Measured errors\n\nFrom `{}` (relsafe replay), confidence {:g} %, gamma at the {:g}-quantile.\n\n",
      r.source, 100.0 * r.options.confidence, r.options.quantile);
  md +=
      "| robot | rows | lag-1 autocorrelation | thinning | n | gamma (empirical) | gamma bound | E|e| bound | E|e|^2 bound |\n";
  md += "|---|---|---|---|---|---|---|---|---|\n";
  for (const MeasuredErrors& v : r.views)
    md += fmt::format("| {} | {} | {:.3f} | every {} | {} | {:.4g} m | {:.4g} m (k = {}) | {:.4g} m | {:.4g} m^2 |\n",
                      v.view, v.rows, v.lag1_autocorrelation, v.thinning_lag * v.sample_stride, v.n, v.gamma_empirical,
                      v.gamma_upper, v.order_k, v.m1_upper, v.m2_upper);
  md += "\n";
  for (const auto& s : r.sentences) md += "- " + s + "\n";
  return md;
}

}  // namespace relsafe::certify
