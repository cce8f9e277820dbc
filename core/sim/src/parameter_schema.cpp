#include "relsafe/sim/parameter_schema.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>

#include "relsafe/sim/input_error.hpp"

namespace relsafe {

namespace {

using Shape = ParameterShape;
using Presence = ParameterPresence;

// Limits shared by several keys (docs/parameters.md, "Ranges", says why these values).
constexpr double kLength = 1e4;      // m: 10 km, beyond any UWB range
constexpr double kSpeed = 1e3;       // m/s and rad/s
constexpr double kGain = 1e4;        // 1/s: class-K gain alpha
constexpr double kTagReach = 100.0;  // m: a tag's offset from its robot's body origin

constexpr ParameterRange open_closed(double lo, double hi) { return {lo, hi, true, false}; }
constexpr ParameterRange closed(double lo, double hi) { return {lo, hi, false, false}; }
constexpr ParameterRange open(double lo, double hi) { return {lo, hi, true, true}; }

ParameterValue number(double x) { return {"", {x}}; }
ParameterValue pair(const std::array<double, 2>& a) { return {"", {a[0], a[1]}}; }
std::array<double, 2> as_pair(const ParameterValue& v) { return {v.numbers.at(0), v.numbers.at(1)}; }

ParameterValue tags_value(const TagMatrix& T) {
  ParameterValue v;
  for (Eigen::Index i = 0; i < T.cols(); ++i) {
    v.numbers.push_back(T(0, i));
    v.numbers.push_back(T(1, i));
  }
  return v;
}
TagMatrix tags_of(const ParameterValue& v) {
  TagMatrix T(2, static_cast<Eigen::Index>(v.numbers.size() / 2));
  for (Eigen::Index i = 0; i < T.cols(); ++i) {
    T(0, i) = v.numbers.at(static_cast<std::size_t>(2 * i));
    T(1, i) = v.numbers.at(static_cast<std::size_t>(2 * i + 1));
  }
  return T;
}

ParameterValue noise_value(const NoiseModel& n) {
  switch (n.kind) {
    case NoiseModel::Kind::uniform: return {"uniform", {n.scale}};
    case NoiseModel::Kind::gaussian: return {"gaussian", {n.scale}};
    case NoiseModel::Kind::none: break;
  }
  return {"none", {}};
}
NoiseModel noise_of(const ParameterValue& v) {
  if (v.text == "uniform") return NoiseModel::uniform(v.numbers.at(0));
  if (v.text == "gaussian") return NoiseModel::gaussian(v.numbers.at(0));
  return NoiseModel::none();
}

// clang-format off
const std::array kSchema{
  ParameterKey{"name", Shape::text, "", {}, Presence::optional, "unnamed", "free text naming the set in reports", "",
    [](const ParameterSet& p) { return ParameterValue{p.name, {}}; },
    [](ParameterSet& p, const ParameterValue& v) { p.name = v.text; }},
  ParameterKey{"description", Shape::text, "", {}, Presence::optional, "empty", "free text", "",
    [](const ParameterSet& p) { return ParameterValue{p.description, {}}; },
    [](ParameterSet& p, const ParameterValue& v) { p.description = v.text; }},
  ParameterKey{"safety.R", Shape::number, "m", open_closed(0, 1e3), Presence::required, "",
    "safety radius; collision iff the distance is below 2R", "",
    [](const ParameterSet& p) { return number(p.R); }, [](ParameterSet& p, const ParameterValue& v) { p.R = v.numbers.at(0); }},
  ParameterKey{"safety.alpha", Shape::number, "1/s", open_closed(0, kGain), Presence::required, "",
    "linear extended class-K gain, alpha(r) = alpha r", "",
    [](const ParameterSet& p) { return number(p.alpha); }, [](ParameterSet& p, const ParameterValue& v) { p.alpha = v.numbers.at(0); }},
  ParameterKey{"safety.w", Shape::pair, "", open_closed(0, 1), Presence::required, "",
    "shares of robot 1 and robot 2 of the barrier's decrease", "the shares sum to 1 (within 1e-9)",
    [](const ParameterSet& p) { return pair(p.w); }, [](ParameterSet& p, const ParameterValue& v) { p.w = as_pair(v); }},
  ParameterKey{"safety.gamma", Shape::pair, "m", open_closed(0, kLength), Presence::required, "",
    "bounds on the norm of each robot's estimation error e (Prop 1, Prop 2)", "",
    [](const ParameterSet& p) { return pair(p.gamma); }, [](ParameterSet& p, const ParameterValue& v) { p.gamma = as_pair(v); }},
  ParameterKey{"safety.kb", Shape::number, "m/s", open_closed(0, kSpeed), Presence::required, "",
    "speed bound, norm of v at most kb (Assumption 1 / 2)", "",
    [](const ParameterSet& p) { return number(p.kb); }, [](ParameterSet& p, const ParameterValue& v) { p.kb = v.numbers.at(0); }},
  ParameterKey{"safety.eta", Shape::number, "", open(0, 1), Presence::optional, "0.5", "PrCBF risk (Thm 6)", "",
    [](const ParameterSet& p) { return number(p.eta); }, [](ParameterSet& p, const ParameterValue& v) { p.eta = v.numbers.at(0); }},
  ParameterKey{"safety.iss.M", Shape::number, "m", closed(0, kLength), Presence::with_group, "0.1",
    "ISS error bound M (Thm 5)", "",
    [](const ParameterSet& p) { return number(p.iss_M); }, [](ParameterSet& p, const ParameterValue& v) { p.iss_M = v.numbers.at(0); }},
  ParameterKey{"safety.iss.Mdot", Shape::number, "m/s", closed(-kSpeed, kSpeed), Presence::optional, "0",
    "derivative of M at the time checked (Thm 5; negative: a shrinking bound)", "",
    [](const ParameterSet& p) { return number(p.iss_Mdot); }, [](ParameterSet& p, const ParameterValue& v) { p.iss_Mdot = v.numbers.at(0); }},
  ParameterKey{"safety.moments.m1", Shape::number, "m", closed(0, kLength), Presence::with_group, "0.125",
    "E of the error norm (Thm 6 without a covariance)", "",
    [](const ParameterSet& p) { return number(p.m1); }, [](ParameterSet& p, const ParameterValue& v) { p.m1 = v.numbers.at(0); }},
  ParameterKey{"safety.moments.m2", Shape::number, "m^2", closed(0, kLength * kLength), Presence::with_group, "0.02",
    "E of the squared error norm (Thm 6 without a covariance)", "m2 >= m1^2 (Jensen)",
    [](const ParameterSet& p) { return number(p.m2); }, [](ParameterSet& p, const ParameterValue& v) { p.m2 = v.numbers.at(0); }},
  ParameterKey{"safety.gamma_h", Shape::number, "m", open_closed(0, 10 * kLength), Presence::optional, "2 rho_max",
    "Lipschitz constant of h on the domain (Thm 5)", "",
    [](const ParameterSet& p) { return number(p.gamma_h); }, [](ParameterSet& p, const ParameterValue& v) { p.gamma_h = v.numbers.at(0); }},
  ParameterKey{"safety.Ts", Shape::number, "s", open_closed(0, 60), Presence::optional, "0.25",
    "sample period T_s: each robot holds its filtered input over [t, t + T_s] (the <family>.sampled claims)", "",
    [](const ParameterSet& p) { return number(p.Ts); }, [](ParameterSet& p, const ParameterValue& v) { p.Ts = v.numbers.at(0); }},
  ParameterKey{"safety.activation_range", Shape::number, "m", open_closed(0, kLength), Presence::optional, "2",
    "measured range below which the filters act (the activation.range claim; a scenario's filter.activation_range)", "",
    [](const ParameterSet& p) { return number(p.activation_range); },
    [](ParameterSet& p, const ParameterValue& v) { p.activation_range = v.numbers.at(0); }},
  ParameterKey{"inputs.v_box", Shape::box, "m/s", closed(-kSpeed, kSpeed), Presence::required, "",
    "U_ad: box of admissible body-frame velocities (vx, vy)", "lo < hi on each axis",
    [](const ParameterSet& p) {
      const auto& b = p.limits.v;
      return ParameterValue{"", {b.lo(0), b.hi(0), b.lo(1), b.hi(1)}};
    },
    [](ParameterSet& p, const ParameterValue& v) {
      p.limits.v.lo = Vec2(v.numbers.at(0), v.numbers.at(2));
      p.limits.v.hi = Vec2(v.numbers.at(1), v.numbers.at(3));
    }},
  ParameterKey{"inputs.omega", Shape::interval, "rad/s", closed(-kSpeed, kSpeed), Presence::required, "",
    "interval of admissible yaw rates", "lo < hi",
    [](const ParameterSet& p) { return ParameterValue{"", {p.limits.omega_lo, p.limits.omega_hi}}; },
    [](ParameterSet& p, const ParameterValue& v) {
      p.limits.omega_lo = v.numbers.at(0);
      p.limits.omega_hi = v.numbers.at(1);
    }},
  ParameterKey{"domain.rho_max", Shape::number, "m", open_closed(0, kLength), Presence::required, "",
    "radius of the analysis domain: distances up to rho_max", "rho_max > 2R",
    [](const ParameterSet& p) { return number(p.rho_max); }, [](ParameterSet& p, const ParameterValue& v) { p.rho_max = v.numbers.at(0); }},
  ParameterKey{"sensors.tags1", Shape::tags, "m", closed(-kTagReach, kTagReach), Presence::required, "",
    "tag positions on robot 1's body", "1 to 8 distinct tags",
    [](const ParameterSet& p) { return tags_value(p.tags1); }, [](ParameterSet& p, const ParameterValue& v) { p.tags1 = tags_of(v); }},
  ParameterKey{"sensors.tags2", Shape::tags, "m", closed(-kTagReach, kTagReach), Presence::required, "",
    "tag positions on robot 2's body", "1 to 8 distinct tags",
    [](const ParameterSet& p) { return tags_value(p.tags2); }, [](ParameterSet& p, const ParameterValue& v) { p.tags2 = tags_of(v); }},
  ParameterKey{"sensors.range_noise", Shape::noise, "m", closed(0, 1e3), Presence::required, "",
    "noise on each measured range: half-width (uniform) or sigma (gaussian)", "",
    [](const ParameterSet& p) { return noise_value(p.range_noise); },
    [](ParameterSet& p, const ParameterValue& v) { p.range_noise = noise_of(v); }},
};
// clang-format on

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') out += {'\\', c};
    else if (u < 0x20 || u == 0x7F) out += fmt::format("\\x{:02X}", u);
    else out += c;
  }
  return out + "\"";
}

std::string number_text(double x) { return fmt::format("{}", x); }

}  // namespace

std::string_view parameter_shape_name(ParameterShape s) {
  switch (s) {
    case Shape::text: return "text";
    case Shape::number: return "number";
    case Shape::pair: return "pair";
    case Shape::interval: return "interval";
    case Shape::box: return "box";
    case Shape::tags: return "tags";
    case Shape::noise: return "noise";
  }
  return "unknown";
}

std::span<const ParameterKey> parameter_schema() { return kSchema; }

const ParameterKey* find_parameter_key(std::string_view dotted_key) {
  for (const ParameterKey& k : kSchema)
    if (k.key == dotted_key) return &k;
  return nullptr;
}

std::string describe_range(const ParameterRange& r) {
  if (r.lo_open && r.hi_open) return fmt::format("a number strictly between {:g} and {:g}", r.lo, r.hi);
  return fmt::format("a number {} {:g} and {} {:g}", r.lo_open ? ">" : ">=", r.lo, r.hi_open ? "<" : "<=", r.hi);
}

std::string yaml_flow_value(const ParameterKey& key, const ParameterValue& v) {
  const auto& x = v.numbers;
  switch (key.shape) {
    case Shape::text: return quoted(v.text);
    case Shape::number: return number_text(x.at(0));
    case Shape::pair:
    case Shape::interval: return fmt::format("[{}, {}]", number_text(x.at(0)), number_text(x.at(1)));
    case Shape::box:
      return fmt::format("[[{}, {}], [{}, {}]]", number_text(x.at(0)), number_text(x.at(1)), number_text(x.at(2)),
                         number_text(x.at(3)));
    case Shape::tags: {
      std::string out = "[";
      for (std::size_t i = 0; i + 1 < x.size(); i += 2)
        out += fmt::format("{}[{}, {}]", i ? ", " : "", number_text(x[i]), number_text(x[i + 1]));
      return out + "]";
    }
    case Shape::noise:
      if (v.text == "uniform") return fmt::format("{{kind: uniform, half_width: {}}}", number_text(x.at(0)));
      if (v.text == "gaussian") return fmt::format("{{kind: gaussian, sigma: {}}}", number_text(x.at(0)));
      return "{kind: none}";
  }
  return "";
}

std::string parameter_set_yaml_text(const ParameterSet& ps) {
  std::string out;
  std::vector<std::string_view> open_groups;  // the mappings the previous key was written in
  for (const ParameterKey& k : kSchema) {
    std::vector<std::string_view> parts;
    for (std::size_t start = 0;;) {
      const std::size_t dot = k.key.find('.', start);
      parts.push_back(k.key.substr(start, dot == std::string_view::npos ? std::string_view::npos : dot - start));
      if (dot == std::string_view::npos) break;
      start = dot + 1;
    }
    std::size_t same = 0;  // groups shared with the previous key
    while (same < open_groups.size() && same + 1 < parts.size() && open_groups[same] == parts[same]) ++same;
    open_groups.resize(same);
    for (std::size_t g = same; g + 1 < parts.size(); ++g) {
      out += fmt::format("{:{}}{}:\n", "", 2 * g, parts[g]);
      open_groups.push_back(parts[g]);
    }
    out += fmt::format("{:{}}{}: {}\n", "", 2 * (parts.size() - 1), parts.back(), yaml_flow_value(k, k.get(ps)));
  }
  return out;
}

std::vector<DerivedMagnitude> derived_magnitudes(const ParameterSet& ps) {
  const double gamma = std::max(ps.gamma[0], ps.gamma[1]);
  const double reach = ps.rho_max + gamma;  // the true |p| = |p_hat + e| over the domain
  const double Mdot = std::abs(ps.iss_Mdot);
  const double speed = std::max({ps.kb, ps.limits.v.lo.cwiseAbs().maxCoeff(), ps.limits.v.hi.cwiseAbs().maxCoeff()});
  return {
      {"alpha * (rho_max + gamma)^2", "safety.alpha, domain.rho_max, safety.gamma", ps.alpha * reach * reach},
      {"kb * (rho_max + gamma)", "safety.kb, inputs.v_box, domain.rho_max, safety.gamma", speed * reach},
      {"alpha * gamma_h * M^2", "safety.alpha, safety.gamma_h, safety.iss.M",
       ps.alpha * ps.gamma_h * ps.iss_M * ps.iss_M},
      {"gamma_h * M * |Mdot|", "safety.gamma_h, safety.iss.M, safety.iss.Mdot", ps.gamma_h * ps.iss_M * Mdot},
      {"(2 / eta) (kb m1 + alpha (m2 + 4 R m1))", "safety.eta, safety.kb, safety.alpha, safety.moments, safety.R",
       (2.0 / ps.eta) * (ps.kb * ps.m1 + ps.alpha * (ps.m2 + 4.0 * ps.R * ps.m1))},
      {"gamma_h * rho_max", "safety.gamma_h, domain.rho_max", ps.gamma_h * ps.rho_max},
  };
}

void check_derived_magnitudes(const ParameterSet& ps) {
  for (const DerivedMagnitude& d : derived_magnitudes(ps))
    if (!(std::abs(d.value) <= kMaxDerivedMagnitude))
      throw InputError(ps.source, d.keys,
                       fmt::format("expected keys whose derived quantity {} is at most {:g}, got {:g}", d.formula,
                                   kMaxDerivedMagnitude, d.value));
}

}  // namespace relsafe
