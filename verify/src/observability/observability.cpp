#include "relsafe/verify/observability.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>

#include "observability_kernel.hpp"
#include "relsafe/sim/input_error.hpp"
#include "relsafe/sim/statistics.hpp"
#include "relsafe/verify/degeneracy.hpp"

namespace relsafe::verify {

RangeVariance range_variance(const NoiseModel& noise) {
  RangeVariance v;
  switch (noise.kind) {
    case NoiseModel::Kind::uniform:
      v.value = noise.variance();
      v.description =
          fmt::format("uniform half-width w = {:g} m -> sigma^2 = w^2/3 = {:.6g} m^2", noise.scale, v.value);
      break;
    case NoiseModel::Kind::gaussian:
      v.value = noise.variance();
      v.description = fmt::format("gaussian sigma = {:g} m -> sigma^2 = {:.6g} m^2", noise.scale, v.value);
      break;
    case NoiseModel::Kind::none:
      v.value = 1.0;
      v.unit_fallback = true;
      v.description =
          "range_noise is 'none' (no variance): unit variance sigma^2 = 1 m^2 used, eigenvalues are those of H^T H "
          "(condition numbers and ranks do not depend on sigma^2)";
      break;
  }
  if (!v.unit_fallback && !(v.value > 0.0)) {
    v.value = 1.0;
    v.unit_fallback = true;
    v.description = "range_noise has zero variance: unit variance sigma^2 = 1 m^2 used instead";
  }
  return v;
}

Mat3 information_matrix(const RelState& x, const TagLayout& layout, double variance) {
  const RangeJacobian H = relative_range_jacobian(x, layout);
  return (H.transpose() * H) / variance;
}

InformationSpectrum information_spectrum(const RangeJacobian& H, double variance) {
  return detail::gram_spectrum(H, variance);
}

InformationSpectrum information_spectrum_at(const RelState& x, const TagLayout& layout, double variance) {
  return detail::gram_spectrum(relative_range_jacobian(x, layout), variance);
}

InformationSpectrum symmetric_spectrum(const Mat3& W) {
  const Mat3 S = 0.5 * (W + W.transpose());
  const Eigen::SelfAdjointEigenSolver<Mat3> es(S, Eigen::EigenvaluesOnly);
  InformationSpectrum s;
  for (int i = 0; i < 3; ++i) s.eig[static_cast<std::size_t>(i)] = std::max(0.0, es.eigenvalues()(i));
  const double det = S.determinant();
  if (s.eig[0] > 0.0 && det > 0.0) {
    const Mat3 Winv = S.inverse();
    s.crlb_position = std::sqrt(std::max(0.0, Winv(0, 0) + Winv(1, 1)));
  } else {
    s.crlb_position = std::numeric_limits<double>::infinity();
  }
  return s;
}

Mat2 rotation_degrees(double psi_deg) {
  const double r = std::remainder(psi_deg, 90.0);  // exact, |r| <= 45
  const long long k = std::llround((psi_deg - r) / 90.0);
  const int quarter = static_cast<int>(((k % 4) + 4) % 4);
  const Mat2 Rr = rotation(r * (std::numbers::pi / 180.0));
  Mat2 Q;
  switch (quarter) {
    case 0: Q << 1, 0, 0, 1; break;
    case 1: Q << 0, -1, 1, 0; break;
    case 2: Q << -1, 0, 0, -1; break;
    default: Q << 0, 1, -1, 0; break;
  }
  return Q * Rr;  // entries are ± those of Rr: exact
}

TagLayout rotate_other_tags(const TagLayout& layout, const Mat2& R) { return TagLayout{layout.self, R * layout.other}; }

// ---------------------------------------------------------------------------------------------

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

bool parse_double(const std::string& s, double& out) {
  const std::string t = trim(s);
  if (t.empty()) return false;
  const char* first = t.data();
  if (*first == '+') ++first;
  const auto res = std::from_chars(first, t.data() + t.size(), out);
  return res.ec == std::errc() && res.ptr == t.data() + t.size() && std::isfinite(out);
}

bool parse_int(const std::string& s, long long& out) {
  const std::string t = trim(s);
  if (t.empty()) return false;
  const auto res = std::from_chars(t.data(), t.data() + t.size(), out);
  return res.ec == std::errc() && res.ptr == t.data() + t.size();
}

constexpr int kMaxAxisPoints = 20001;
constexpr double kMaxGridMetres = 1e4;    // the parameter schema's length limit
constexpr double kMaxGridDegrees = 3600;  // ten turns

}  // namespace

MapGrid parse_grid_spec(const std::string& spec, const MapGrid& defaults) {
  MapGrid g = defaults;
  const std::string what = "--grid";
  const std::string form = "LO:HI:N (numbers LO <= HI, integer N >= 1) or a single value";
  bool seen[3] = {false, false, false};
  std::size_t start = 0;
  const std::string s = trim(spec);
  if (s.empty()) return g;
  while (start <= s.size()) {
    const auto comma = s.find(',', start);
    const std::string item = trim(s.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    start = comma == std::string::npos ? s.size() + 1 : comma + 1;
    if (item.empty())
      throw InputError(what, "",
                       "expected AXIS=LO:HI:N items separated by commas, got an empty item in '" + spec + "'");
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      throw InputError(what, "", "expected AXIS=LO:HI:N with AXIS one of x, y, psi, got '" + item + "'");
    const std::string name = trim(item.substr(0, eq));
    const std::string value = trim(item.substr(eq + 1));
    int idx = -1;
    if (name == "x") idx = 0;
    if (name == "y") idx = 1;
    if (name == "psi") idx = 2;
    if (idx < 0) throw InputError(what, name, "expected an axis name x, y or psi (psi in degrees)");
    if (seen[idx]) throw InputError(what, name, "expected each axis at most once");
    seen[idx] = true;
    GridAxis a;
    std::vector<std::string> parts;
    std::size_t p0 = 0;
    while (true) {
      const auto c = value.find(':', p0);
      parts.push_back(value.substr(p0, c == std::string::npos ? std::string::npos : c - p0));
      if (c == std::string::npos) break;
      p0 = c + 1;
    }
    if (parts.size() == 1) {
      if (!parse_double(parts[0], a.lo)) throw InputError(what, name, "expected " + form + ", got '" + value + "'");
      a.hi = a.lo;
      a.n = 1;
    } else if (parts.size() == 3) {
      long long n = 0;
      if (!parse_double(parts[0], a.lo) || !parse_double(parts[1], a.hi) || !parse_int(parts[2], n))
        throw InputError(what, name, "expected " + form + ", got '" + value + "'");
      if (n < 1 || n > kMaxAxisPoints)
        throw InputError(what, name,
                         fmt::format("expected a number of points N from 1 to {}, got {}", kMaxAxisPoints, n));
      if (a.lo > a.hi) throw InputError(what, name, fmt::format("expected LO <= HI, got {:g} > {:g}", a.lo, a.hi));
      if (n > 1 && !(a.lo < a.hi))
        throw InputError(what, name, fmt::format("expected LO < HI for N = {} points, got LO = HI = {:g}", n, a.lo));
      if (n == 1 && a.lo != a.hi)
        throw InputError(what, name, "expected LO = HI for a single point (or write the value alone)");
      a.n = static_cast<int>(n);
    } else {
      throw InputError(what, name, "expected " + form + ", got '" + value + "'");
    }
    const double limit = idx == 2 ? kMaxGridDegrees : kMaxGridMetres;
    if (!(std::abs(a.lo) <= limit && std::abs(a.hi) <= limit))
      throw InputError(what, name,
                       fmt::format("expected values from {:g} to {:g}{}, got '{}'", -limit, limit,
                                   idx == 2 ? " degrees" : " m", value));
    (idx == 0 ? g.x : idx == 1 ? g.y : g.psi_deg) = a;
  }
  if (g.size() > kMaxMapPoses)
    throw InputError(what, "",
                     fmt::format("expected at most {} poses in total, got {} x {} x {} = {}", kMaxMapPoses, g.x.n,
                                 g.y.n, g.psi_deg.n, g.size()));
  return g;
}

std::string format_grid_spec(const MapGrid& g) {
  auto axis = [](const char* name, const GridAxis& a) {
    if (a.n == 1) return fmt::format("{}={:.17g}", name, a.lo);
    return fmt::format("{}={:.17g}:{:.17g}:{}", name, a.lo, a.hi, a.n);
  };
  return axis("x", g.x) + "," + axis("y", g.y) + "," + axis("psi", g.psi_deg);
}

RelState ObservabilityMap::pose(std::size_t k) const {
  const std::size_t nx = static_cast<std::size_t>(grid.x.n), ny = static_cast<std::size_t>(grid.y.n);
  const int i = static_cast<int>(k % nx), j = static_cast<int>((k / nx) % ny), s = static_cast<int>(k / (nx * ny));
  return RelState(grid.x.at(i), grid.y.at(j), grid.psi_deg.at(s) * std::numbers::pi / 180.0);
}

WorstOverHeading worst_over_heading(const ObservabilityMap& map) {
  WorstOverHeading w;
  w.nx = map.grid.x.n;
  w.ny = map.grid.y.n;
  const std::size_t cells = static_cast<std::size_t>(w.nx) * static_cast<std::size_t>(w.ny);
  w.lambda1.assign(cells, std::numeric_limits<double>::infinity());
  w.condition.assign(cells, 0.0);
  w.crlb_position.assign(cells, 0.0);
  w.rank.assign(cells, 3);
  w.flags.assign(cells, 0);
  w.worst_slice.assign(cells, 0);
  for (int s = 0; s < map.grid.psi_deg.n; ++s)
    for (std::size_t c = 0; c < cells; ++c) {
      const std::size_t k = static_cast<std::size_t>(s) * cells + c;
      if (map.lambda1[k] < w.lambda1[c]) {
        w.lambda1[c] = map.lambda1[k];
        w.worst_slice[c] = s;
      }
      w.condition[c] = std::max(w.condition[c], map.condition(k));
      w.crlb_position[c] = std::max(w.crlb_position[c], map.crlb_position[k]);
      w.rank[c] = std::min(w.rank[c], map.rank[k]);
      w.flags[c] = static_cast<std::uint8_t>(w.flags[c] | map.flags[k]);
    }
  return w;
}

MapStatistics map_statistics(const ObservabilityMap& map, double r_min, double r_max, int slice) {
  MapStatistics st;
  std::vector<double> l1, crlb;
  st.min_lambda1 = std::numeric_limits<double>::infinity();
  const std::size_t nx = static_cast<std::size_t>(map.grid.x.n), ny = static_cast<std::size_t>(map.grid.y.n);
  const std::size_t first = slice >= 0 ? static_cast<std::size_t>(slice) * nx * ny : 0;
  const std::size_t last = slice >= 0 ? std::min(first + nx * ny, map.lambda1.size()) : map.lambda1.size();
  for (std::size_t k = first; k < last; ++k) {
    const double x = map.grid.x.at(static_cast<int>(k % nx)), y = map.grid.y.at(static_cast<int>((k / nx) % ny));
    const double r = std::hypot(x, y);
    if (r < r_min || r > r_max) continue;
    ++st.cells;
    st.rank_deficient += map.rank[k] < 3 ? 1 : 0;
    st.all_collinear += (map.flags[k] & kAllCollinear) ? 1 : 0;
    st.three_collinear += (map.flags[k] & kThreeCollinear) ? 1 : 0;
    st.coincident += (map.flags[k] & kCoincident) ? 1 : 0;
    if (map.lambda1[k] < st.min_lambda1) {
      st.min_lambda1 = map.lambda1[k];
      st.argmin = k;
    }
    st.max_condition = std::max(st.max_condition, map.condition(k));
    l1.push_back(map.lambda1[k]);
    crlb.push_back(map.crlb_position[k]);
  }
  if (st.cells == 0) st.min_lambda1 = std::numeric_limits<double>::quiet_NaN();
  st.median_lambda1 = relsafe::quantile(l1, 0.5);  // the one definition (relsafe/sim/statistics.hpp)
  st.median_crlb_position = relsafe::quantile(crlb, 0.5);
  st.p95_crlb_position = relsafe::quantile(crlb, 0.95);
  return st;
}

}  // namespace relsafe::verify
