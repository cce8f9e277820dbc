#pragma once
/// @file generators.hpp
/// RapidCheck generators for relsafe's core types, for use in property tests (ours and yours).
///
/// All real-valued generators draw on a fine uniform grid independent of RapidCheck's `size`
/// (so every test case explores the whole range) and shrink towards a simple value (0 or `lo`).
/// Include <rapidcheck.h> (or <rapidcheck/gtest.h>) before or after this header; it needs Eigen and
/// relsafe::core only.
///
/// The `showValue` overloads in namespace relsafe let RapidCheck print counterexamples of these types.
#include <rapidcheck.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <ostream>

#include "relsafe/core/conditions.hpp"
#include "relsafe/core/range_model.hpp"
#include "relsafe/core/relative_dynamics.hpp"
#include "relsafe/core/safety_filter.hpp"
#include "relsafe/core/se2.hpp"

namespace relsafe::testing {

namespace detail {
inline constexpr std::int64_t kGridSteps = std::int64_t{1} << 40;  ///< resolution of real generators
/// Integer in [0, n), uniform regardless of RapidCheck's size, shrinking towards 0.
inline rc::Gen<std::int64_t> full_range_index(std::int64_t n) {
  return rc::gen::resize(rc::kNominalSize, rc::gen::inRange<std::int64_t>(0, n));
}
}  // namespace detail

/// Integer uniform in [0, n) (n ≥ 1) whatever RapidCheck's size, shrinking towards 0.
inline rc::Gen<int> uniform_index(int n) {
  return rc::gen::map(detail::full_range_index(n), [](std::int64_t k) { return static_cast<int>(k); });
}

/// Uniform real in [lo, hi) (requires lo < hi), shrinking towards lo.
inline rc::Gen<double> real_in(double lo, double hi) {
  return rc::gen::map(detail::full_range_index(detail::kGridSteps), [lo, hi](std::int64_t k) {
    return lo + (hi - lo) * (static_cast<double>(k) / static_cast<double>(detail::kGridSteps));
  });
}

/// Uniform real in the half-open (−s, s] (s > 0), shrinking towards 0.
inline rc::Gen<double> symmetric_real(double s) {
  // zig-zag k = 0, 1, 2, 3, ... -> j = 0, 1, -1, 2, ...: j ranges over (−K, K] and shrinks to 0
  constexpr std::int64_t K = detail::kGridSteps;
  return rc::gen::map(detail::full_range_index(2 * K), [s](std::int64_t k) {
    const std::int64_t j = (k % 2 == 1) ? (k + 1) / 2 : -(k / 2);
    return s * (static_cast<double>(j) / static_cast<double>(K));
  });
}

/// Heading uniform in (−π, π] (π itself is reachable), shrinking towards 0.
inline rc::Gen<double> heading() { return symmetric_real(std::numbers::pi); }

/// Point uniformly distributed (by area) in the annulus r_min ≤ ‖p‖ < r_max (r_min may be 0: a disk).
inline rc::Gen<Vec2> position_in_annulus(double r_min, double r_max) {
  return rc::gen::exec([r_min, r_max]() {
    const double u = *real_in(0.0, 1.0);
    const double th = *heading();
    const double r = std::sqrt(r_min * r_min + u * (r_max * r_max - r_min * r_min));
    return Vec2(r * std::cos(th), r * std::sin(th));
  });
}

/// Point uniformly distributed in the disk ‖p‖ < radius.
inline rc::Gen<Vec2> position_in_disk(double radius) { return position_in_annulus(0.0, radius); }

/// Relative state x = [p; ψ] with ‖p‖ < radius and ψ in (−π, π].
inline rc::Gen<RelState> relative_state(double radius) {
  return rc::gen::exec([radius]() {
    const Vec2 p = *position_in_disk(radius);
    return RelState(p(0), p(1), *heading());
  });
}

/// Relative state with r_min ≤ ‖p‖ < r_max and ψ in (−π, π].
inline rc::Gen<RelState> relative_state_in_annulus(double r_min, double r_max) {
  return rc::gen::exec([r_min, r_max]() {
    const Vec2 p = *position_in_annulus(r_min, r_max);
    return RelState(p(0), p(1), *heading());
  });
}

/// World pose with ‖p‖ < radius and ψ in (−π, π].
inline rc::Gen<Pose2> pose(double radius) {
  return rc::gen::exec([radius]() { return Pose2{*position_in_disk(radius), *heading()}; });
}

/// Body twist with each velocity component in (−v_max, v_max] and ω in (−omega_max, omega_max].
inline rc::Gen<Twist2> twist(double v_max, double omega_max) {
  return rc::gen::exec([v_max, omega_max]() {
    return Twist2{Vec2(*symmetric_real(v_max), *symmetric_real(v_max)), *symmetric_real(omega_max)};
  });
}

/// Smallest distance between two columns of a tag matrix (+∞ for one tag).
inline double min_tag_separation(const TagMatrix& tags) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < tags.cols(); ++i)
    for (Eigen::Index j = 0; j < i; ++j) best = std::min(best, (tags.col(i) - tags.col(j)).norm());
  return best;
}

/// n tags (1 ≤ n ≤ kMaxTags) within `reach` of the body origin, pairwise at least `min_separation` apart.
inline rc::Gen<TagMatrix> tag_set(int n, double reach = 0.5, double min_separation = 0.02) {
  return rc::gen::suchThat(rc::gen::exec([n, reach]() {
                             TagMatrix t(2, n);
                             for (int i = 0; i < n; ++i) t.col(i) = *position_in_disk(reach);
                             return t;
                           }),
                           [min_separation](const TagMatrix& t) { return min_tag_separation(t) >= min_separation; });
}

/// Tag layout with n_self tags on the estimating robot and n_other on the other (default 2 and 2, as in the thesis).
inline rc::Gen<TagLayout> tag_layout(int n_self = 2, int n_other = 2, double reach = 0.5) {
  return rc::gen::exec([n_self, n_other, reach]() {
    return TagLayout{*tag_set(n_self, reach), *tag_set(n_other, reach)};
  });
}

/// Tag layout with 1 to kMaxTags tags on each robot (counts drawn uniformly).
inline rc::Gen<TagLayout> tag_layout_any_count(double reach = 0.5) {
  return rc::gen::exec([reach]() {
    const int ns = 1 + *uniform_index(kMaxTags);
    const int no = 1 + *uniform_index(kMaxTags);
    return *tag_layout(ns, no, reach);
  });
}

/// n tags at the corners of a regular polygon of circumradius `radius` about the body origin, the first
/// at angle `phase` (rad): e.g. six antennas on a hexagon of radius 0.16 m (a 0.32 m hexagon).
inline TagMatrix regular_polygon_tags(int n, double radius, double phase = 0.0) {
  TagMatrix t(2, n);
  for (int i = 0; i < n; ++i) {
    const double a = phase + 2.0 * std::numbers::pi * i / n;
    t.col(i) = radius * Vec2(std::cos(a), std::sin(a));
  }
  return t;
}

/// n tags on the body x axis, evenly spaced over [−half_length, half_length] (a collinear layout).
inline TagMatrix collinear_tags(int n, double half_length) {
  TagMatrix t(2, n);
  for (int i = 0; i < n; ++i) t.col(i) = Vec2(n == 1 ? 0.0 : -half_length + 2.0 * half_length * i / (n - 1), 0.0);
  return t;
}

/// The thesis layout (§4.4): tags at (±0.2, 0) on both robots.
inline TagLayout thesis_tag_layout() {
  TagMatrix t(2, 2);
  t << 0.2, -0.2, 0.0, 0.0;
  return TagLayout{t, t};
}

/// ConditionParams<double> with every constant positive, w and η in (0,1) and Jensen-consistent moments m1² ≤ m2.
inline rc::Gen<ConditionParams<double>> condition_params() {
  return rc::gen::exec([]() {
    ConditionParams<double> c{};
    c.R = *real_in(0.05, 1.0);
    c.alpha = *real_in(0.05, 3.0);
    c.w = *real_in(0.01, 0.99);
    c.gamma = *real_in(0.001, 1.0);
    c.kb = *real_in(0.05, 2.0);
    c.eta = *real_in(0.01, 0.99);
    c.M = *real_in(0.001, 0.5);
    c.Mdot = *real_in(-0.5, 0.5);
    c.gamma_h = *real_in(0.1, 20.0);
    c.m1 = *real_in(0.001, 0.5);
    c.m2 = c.m1 * c.m1 * (*real_in(1.0, 4.0));
    return c;
  });
}

/// Velocity box lo < 0 < hi in each coordinate with extents up to `max_extent`.
inline rc::Gen<VelocityBox> velocity_box(double max_extent = 1.0) {
  return rc::gen::exec([max_extent]() {
    VelocityBox b;
    for (int i = 0; i < 2; ++i) {
      b.lo(i) = -*real_in(0.01 * max_extent, max_extent);
      b.hi(i) = *real_in(0.01 * max_extent, max_extent);
    }
    return b;
  });
}

/// Admissible velocity: uniform in the box [lo, hi).
inline rc::Gen<Vec2> velocity_in_box(const VelocityBox& box) {
  return rc::gen::exec([box]() { return Vec2(*real_in(box.lo(0), box.hi(0)), *real_in(box.lo(1), box.hi(1))); });
}

/// Velocity with ‖v‖ < kb (uniform by area in the kb-disk).
inline rc::Gen<Vec2> velocity_in_ball(double kb) { return position_in_disk(kb); }

}  // namespace relsafe::testing

namespace relsafe {
/// RapidCheck printers (found by ADL) for counterexamples.
inline void showValue(const Pose2& x, std::ostream& os) {
  os << "Pose2{p=(" << x.p(0) << ", " << x.p(1) << "), psi=" << x.psi << "}";
}
inline void showValue(const Twist2& u, std::ostream& os) {
  os << "Twist2{v=(" << u.v(0) << ", " << u.v(1) << "), omega=" << u.omega << "}";
}
inline void showValue(const TagLayout& l, std::ostream& os) {
  const Eigen::IOFormat f(Eigen::FullPrecision, 0, ", ", "; ", "", "", "[", "]");
  os << "TagLayout{self=" << l.self.format(f) << ", other=" << l.other.format(f) << "}";
}
inline void showValue(const VelocityBox& b, std::ostream& os) {
  os << "VelocityBox{lo=(" << b.lo(0) << ", " << b.lo(1) << "), hi=(" << b.hi(0) << ", " << b.hi(1) << ")}";
}
inline void showValue(const ConditionParams<double>& c, std::ostream& os) {
  os << "ConditionParams{R=" << c.R << ", alpha=" << c.alpha << ", w=" << c.w << ", gamma=" << c.gamma
     << ", kb=" << c.kb << ", eta=" << c.eta << ", M=" << c.M << ", Mdot=" << c.Mdot << ", gamma_h=" << c.gamma_h
     << ", m1=" << c.m1 << ", m2=" << c.m2 << "}";
}
}  // namespace relsafe
