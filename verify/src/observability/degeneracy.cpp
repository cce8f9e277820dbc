#include "relsafe/verify/degeneracy.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "degeneracy_internal.hpp"

namespace relsafe::verify {

std::vector<std::string> degeneracy_kinds(std::uint8_t flags) {
  std::vector<std::string> k;
  if (flags & kAllCollinear) k.emplace_back("all_collinear");
  if (flags & kThreeCollinear) k.emplace_back("three_collinear");
  if (flags & kCoincident) k.emplace_back("coincident");
  return k;
}

std::string degeneracy_label(std::uint8_t flags) {
  const auto k = degeneracy_kinds(flags);
  if (k.empty()) return "none";
  std::string s = k.front();
  for (std::size_t i = 1; i < k.size(); ++i) s += "|" + k[i];
  return s;
}

TagPoints tag_points(const Vec2& p, const TagLayout& rotated_layout) {
  TagPoints t;
  t.n_self = static_cast<int>(rotated_layout.self.cols());
  t.n_other = static_cast<int>(rotated_layout.other.cols());
  for (int n = 0; n < t.n_self; ++n) t.pt[static_cast<std::size_t>(n)] = rotated_layout.self.col(n);
  for (int m = 0; m < t.n_other; ++m)
    t.pt[static_cast<std::size_t>(t.n_self + m)] = p + rotated_layout.other.col(m);  // as in (3.7) at ψ = 0
  return t;
}

TagPoints tag_points_at(const RelState& x, const TagLayout& layout) {
  TagLayout rotated = layout;
  rotated.other = rotation(x(2)) * layout.other;
  return tag_points(x.head<2>(), rotated);
}

std::uint8_t degeneracy_flags(const TagPoints& t) { return detail::classify(t, nullptr); }

DegeneracyReport classify_tag_points(const TagPoints& t) {
  DegeneracyReport r;
  detail::classify(t, &r);
  return r;
}

double collinearity_width(const TagPoints& t) {
  const int n = t.size();
  double best = std::numeric_limits<double>::infinity();
  bool any_pair = false;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) {
      const Vec2 d = t.pt[static_cast<std::size_t>(b)] - t.pt[static_cast<std::size_t>(a)];
      const double len = d.norm();
      if (!(len > 0.0)) continue;
      any_pair = true;
      const Vec2 nrm(-d.y() / len, d.x() / len);
      double lo = 0.0, hi = 0.0;
      for (int k = 0; k < n; ++k) {
        const double s = nrm.dot(t.pt[static_cast<std::size_t>(k)] - t.pt[static_cast<std::size_t>(a)]);
        lo = std::min(lo, s);
        hi = std::max(hi, s);
      }
      best = std::min(best, hi - lo);  // width of the strip parallel to ab holding every point
    }
  return any_pair ? best : 0.0;
}

LayoutDegeneracy layout_degeneracy(const TagLayout& layout) {
  LayoutDegeneracy d;
  auto collinear3 = [](const TagMatrix& T) {
    const int n = static_cast<int>(T.cols());
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        for (int k = j + 1; k < n; ++k)
          if (detail::collinear_exact(detail::exact_point(T.col(i)), detail::exact_point(T.col(j)),
                                      detail::exact_point(T.col(k))))
            return true;
    return false;
  };
  if (layout.self.cols() < 2 || layout.other.cols() < 2) {
    d.single_tag = true;
    d.notes.push_back(
        "a robot carries a single tag: every range line passes through that tag, so a rotation about it is "
        "unobservable and the snapshot information has rank <= 2 at every pose");
  }
  d.self_collinear3 = collinear3(layout.self);
  d.other_collinear3 = collinear3(layout.other);
  if (d.self_collinear3) d.notes.push_back("three or more of robot 1's tags are collinear (exact)");
  if (d.other_collinear3) d.notes.push_back("three or more of robot 2's tags are collinear (exact, body frame)");
  return d;
}

}  // namespace relsafe::verify
