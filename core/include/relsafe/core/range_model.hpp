#pragma once
/// @file range_model.hpp
/// UWB range model (3.6)–(3.7) and its Jacobian (4.28), for N_self tags on the robot that runs the
/// estimator and N_other tags on the other robot (the thesis has two each; any planar layout of up to
/// kMaxTags each).
///
/// Range ordering (as in (4.28): d^13, d^23, d^14, d^24): index k = n + N_self·m, n over own tags.
/// Storage is fixed-capacity (no heap allocation in an EKF step). Eigen stores a fixed-capacity
/// dynamic vector or matrix packed in its actual size and copies only that, so the capacity costs
/// stack space, not time.
#include <Eigen/Core>
#include <cmath>
#include <stdexcept>

#include "relsafe/core/relative_dynamics.hpp"
#include "relsafe/core/scalar.hpp"

namespace relsafe {

inline constexpr int kMaxTags = 8;
inline constexpr int kMaxRanges = kMaxTags * kMaxTags;

using TagMatrix = Eigen::Matrix<double, 2, Eigen::Dynamic, 0, 2, kMaxTags>;  ///< columns: tag positions
using RangeVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRanges, 1>;
using RangeMask = Eigen::Matrix<bool, Eigen::Dynamic, 1, 0, kMaxRanges, 1>;
using RangeJacobian = Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kMaxRanges, 3>;

/// Tag positions in each body frame, seen from the robot that estimates: `self` holds r_n^1, `other` r_m^2.
struct TagLayout {
  TagMatrix self;
  TagMatrix other;

  int num_ranges() const { return static_cast<int>(self.cols() * other.cols()); }
  int range_index(int n, int m) const { return n + static_cast<int>(self.cols()) * m; }
  /// The same physical layout seen from the other robot.
  TagLayout swapped() const { return TagLayout{other, self}; }
};

/// Lever arm p + R(ψ) r_m − r_n between tag n (own) and tag m (other), in the own frame (3.7).
template <class T>
Vec2T<T> tag_offset(const Vec2T<T>& p, const T& psi, const Vec2T<T>& r_n, const Vec2T<T>& r_m) {
  return p + rotation(psi) * r_m - r_n;
}

/// d^{nm}(x) = ‖p_12^1 + R_2^1 r_m^2 − r_n^1‖ (3.7).
template <class T>
T tag_range(const Vec2T<T>& p, const T& psi, const Vec2T<T>& r_n, const Vec2T<T>& r_m) {
  const Vec2T<T> d = tag_offset(p, psi, r_n, r_m);
  return scalar_sqrt(T(d(0) * d(0) + d(1) * d(1)));
}

/// All noiseless ranges d(x) in the layout's order, with R = R(ψ) given: tag_range's operations (3.7) with
/// one rotation for all tag pairs, so the same bits when R = rotation(ψ).
inline RangeVector ranges(const Vec2& p, const Mat2& R, const TagLayout& layout) {
  RangeVector d(layout.num_ranges());
  for (int m = 0; m < layout.other.cols(); ++m) {
    const Vec2 Rr_m = R * layout.other.col(m);
    for (int n = 0; n < layout.self.cols(); ++n) {
      const double lx = (p(0) + Rr_m(0)) - layout.self(0, n), ly = (p(1) + Rr_m(1)) - layout.self(1, n);
      d(layout.range_index(n, m)) = std::sqrt(lx * lx + ly * ly);
    }
  }
  return d;
}

/// All noiseless ranges d(x) in the layout's order.
inline RangeVector ranges(const RelState& x, const TagLayout& layout) {
  return ranges(x.head<2>(), rotation(x(2)), layout);
}

/// One row of H (4.28) from the lever arm l = p + R r_m − r_n and w = R [1]_× r_m: [uᵀ, uᵀ w] with
/// u = l / ‖l‖; a zero row where ‖l‖ = 0 (the gradient is undefined there: no information).
/// Branch-free (selects only), so that a loop of it over many poses vectorizes (observability maps).
inline void range_jacobian_row(double lx, double ly, double wx, double wy, double& h0, double& h1, double& h2) {
  const double len = std::sqrt(lx * lx + ly * ly);
  const bool defined = !(len <= 0.0);
  const double ux = lx / len, uy = ly / len;  // NaN at len = 0, not selected
  h0 = defined ? ux : 0.0;
  h1 = defined ? uy : 0.0;
  h2 = defined ? ux * wx + uy * wy : 0.0;
}

/// H = ∂d/∂x (4.28): row (n,m) = [u^T, u^T R_2^1 [1]_× r_m] with u the unit lever arm.
/// At a zero range the gradient is undefined; the row is set to zero (no information).
inline RangeJacobian relative_range_jacobian(const RelState& x, const TagLayout& layout) {
  RangeJacobian H(layout.num_ranges(), 3);
  const Vec2 p = x.head<2>();
  const Mat2 R = rotation(x(2));
  for (int m = 0; m < layout.other.cols(); ++m) {
    const Vec2 Rr_m = R * layout.other.col(m);
    const Vec2 w = R * unit_skew() * layout.other.col(m);
    for (int n = 0; n < layout.self.cols(); ++n) {
      const int k = layout.range_index(n, m);
      range_jacobian_row((p(0) + Rr_m(0)) - layout.self(0, n), (p(1) + Rr_m(1)) - layout.self(1, n), w(0), w(1),
                         H(k, 0), H(k, 1), H(k, 2));
    }
  }
  return H;
}

/// ranges(x, layout) and relative_range_jacobian(x, layout) in one pass, with R = R(ψ) given: the same
/// operations as the two functions, so the same bits when R = rotation(ψ) (the EKF's update evaluates both;
/// after an exact prediction it passes the R(ψ⁺) the prediction composed, saving a sincos).
inline void ranges_and_jacobian(const Vec2& p, const Mat2& R, const TagLayout& layout, RangeVector& d,
                                RangeJacobian& H) {
  const int nr = layout.num_ranges();
  d.resize(nr);
  H.resize(nr, 3);
  for (int m = 0; m < layout.other.cols(); ++m) {
    const Vec2 Rr_m = R * layout.other.col(m);
    const Vec2 w = R * unit_skew() * layout.other.col(m);
    for (int n = 0; n < layout.self.cols(); ++n) {
      const int k = layout.range_index(n, m);
      const double lx = (p(0) + Rr_m(0)) - layout.self(0, n), ly = (p(1) + Rr_m(1)) - layout.self(1, n);
      d(k) = std::sqrt(lx * lx + ly * ly);  // tag_range (3.7)
      range_jacobian_row(lx, ly, w(0), w(1), H(k, 0), H(k, 1), H(k, 2));
    }
  }
}

inline void ranges_and_jacobian(const RelState& x, const TagLayout& layout, RangeVector& d, RangeJacobian& H) {
  ranges_and_jacobian(x.head<2>(), rotation(x(2)), layout, d, H);
}

/// Systematic range error per antenna pair (layout order): the measured range is d + b_k(d) for the
/// true range d, with
///   - none:     b_k = 0;
///   - constant: b_k = c_k;
///   - affine:   b_k(d) = c_k + s_k d (a bias that changes with distance, e.g. larger at short range).
/// The EKF predicts d̂_k + b_k(d̂_k) and differentiates it: the row H_k of (4.28) becomes (1 + s_k) H_k.
struct RangeBias {
  enum class Kind { none, constant, affine };
  Kind kind = Kind::none;
  RangeVector offset;  ///< c_k (m), one per pair (constant and affine)
  RangeVector slope;   ///< s_k (dimensionless), one per pair (affine)

  static RangeBias none() { return {}; }
  static RangeBias constant(const RangeVector& c) { return {Kind::constant, c, RangeVector()}; }
  static RangeBias affine(const RangeVector& c, const RangeVector& s) { return {Kind::affine, c, s}; }

  /// d ↦ d + b(d) and H ↦ (1 + s) H, row by row (d and H of ranges_and_jacobian).
  void apply(RangeVector& d, RangeJacobian& H) const {
    if (kind == Kind::none) return;
    for (Eigen::Index k = 0; k < d.size(); ++k) {
      const double s = kind == Kind::affine ? slope(k) : 0.0;
      d(k) = offset(k) + (1.0 + s) * d(k);
      if (s != 0.0) H.row(k) *= 1.0 + s;
    }
  }
  /// The same bias for the other robot's view of the layout (TagLayout::swapped): pair (n, m) moves from
  /// index n + N_self·m to m + N_other·n.
  RangeBias swapped(const TagLayout& layout) const;
  /// nullptr when the sizes fit `num_ranges` and every slope keeps 1 + s_k > 0, else what is wrong.
  const char* check(int num_ranges) const {
    if (kind == Kind::none) return nullptr;
    if (offset.size() != num_ranges) return "RangeBias: one offset per range pair expected";
    if (kind == Kind::affine) {
      if (slope.size() != num_ranges) return "RangeBias: one slope per range pair expected";
      if (!((slope.array() > -1.0).all())) return "RangeBias: slopes must be > -1 (1 + s is the range scale)";
    }
    return nullptr;
  }
};

/// A per-pair vector (variances, bias offsets, ...) in the order of layout.swapped(): entry n + N_self·m
/// moves to m + N_other·n. Empty stays empty.
inline RangeVector swap_pair_order(const RangeVector& v, const TagLayout& layout) {
  if (v.size() == 0) return v;
  const int ns = static_cast<int>(layout.self.cols()), no = static_cast<int>(layout.other.cols());
  RangeVector out(v.size());
  for (int m = 0; m < no; ++m)
    for (int n = 0; n < ns; ++n) out(m + no * n) = v(n + ns * m);
  return out;
}

inline RangeBias RangeBias::swapped(const TagLayout& layout) const {
  return {kind, swap_pair_order(offset, layout), swap_pair_order(slope, layout)};
}

}  // namespace relsafe
