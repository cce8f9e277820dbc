#pragma once
/// @file mirror_twin.hpp
/// The mirror twin of a relative pose: the other pose that gives the same noiseless ranges (3.7).
/// See docs/trust.md for the derivation and figures.
///
/// Setting (robot 1's view; robot 2's is TagLayout::swapped). A relative pose x = (p, ψ) is the rigid
/// motion T(y) = p + R(ψ) y from robot 2's body frame to robot 1's; robot 2's tags sit at q_m = T(r_m)
/// and the ranges are d_nm = ‖T(r_m) − r_n‖.
///
///  - σ: the reflection across robot 1's tag line L₁ (in frame 1). It fixes every own tag r_n, so
///    ‖σ(q) − r_n‖ = ‖q − r_n‖: reflecting robot 2's tags keeps all ranges. (Needs all own tags on one line.)
///  - τ: the reflection across robot 2's tag line L₂ (in frame 2). It fixes every r_m.
///  - Twin:  T' = σ ∘ T ∘ τ.  It is a proper rigid motion (two reflections), and T'(r_m) = σ(T(r_m)), so
///    d_nm(T') = d_nm(T) exactly:
///        R(ψ') = Ref₁ R(ψ) Ref₂  (ψ' = 2θ₁ − 2θ₂ − ψ, θ_i the direction angles of the lines),
///        p'    = a₁ + Ref₁ (p + R(ψ)(a₂ − Ref₂ a₂) − a₁),
///    with L_i = {a_i + t u_i} and Ref_i = 2u_i u_iᵀ/(u_iᵀu_i) − I.
///  - The other construction — reflect robot 1 across robot 2's tag line, in frame 2 — gives
///    T''⁻¹ = τ ∘ T⁻¹ ∘ σ, i.e. T'' = σ ∘ T ∘ τ = T' again, and composing the two reflections returns T.
///    So there is exactly ONE twin, not three: the "up to four hypotheses" collapse to {T, T'}.
///  - Existence: both robots' tags must be collinear (≥ 2 distinct tags each). With three or more
///    non-collinear own tags no reflection fixes them all; with three or more non-collinear tags on
///    robot 2 the reflected tag set is not a proper rigid image of its layout (an improper isometry
///    fixing three non-collinear points does not exist). A robot with a single tag has a continuous
///    ambiguity (rotation about the tag), not an isolated twin; no twin is reported then either.
///  - The twin coincides with the truth exactly when σ∘T∘τ = T, e.g. when all four tags are collinear
///    (the rank-deficient snapshot of docs/observability.md).
///
/// Everything is written once as templates over the scalar type using field operations only (no
/// trigonometry), so the same formulas run in double and in exact rationals with a rational rotation
/// (c, s), c² + s² = 1 (tests/core/twin_exact_test.cpp checks the ranges exactly with CGAL::Exact_rational).
#include <Eigen/Core>
#include <optional>
#include <string>

#include "relsafe/core/range_model.hpp"

namespace relsafe {

/// The line {a + t u : t ∈ ℝ}, u ≠ 0.
template <class T>
struct MirrorLineT {
  Vec2T<T> a;
  Vec2T<T> u;
};

/// A rigid motion y ↦ p + R y with R a rotation matrix (R = [c, −s; s, c]).
template <class T>
struct RigidMotionT {
  Vec2T<T> p;
  Mat2T<T> R;
};

/// Ref = 2uuᵀ/(uᵀu) − I: the linear part of the reflection across a line of direction u.
template <class T>
Mat2T<T> reflection_matrix(const Vec2T<T>& u) {
  const T n = u(0) * u(0) + u(1) * u(1);
  const T c2 = (u(0) * u(0) - u(1) * u(1)) / n;  // cos 2θ
  const T s2 = T(2) * u(0) * u(1) / n;           // sin 2θ
  Mat2T<T> M;
  M << c2, s2, s2, T(0) - c2;
  return M;
}

/// σ(x) = a + Ref (x − a): reflection of x across the line.
template <class T>
Vec2T<T> reflect_point(const Vec2T<T>& x, const MirrorLineT<T>& line) {
  return line.a + reflection_matrix(line.u) * Vec2T<T>(x - line.a);
}

/// The twin's position alone, p' = a₁ + Ref₁ (p + R(ψ) τ(0) − a₁) with τ(0) = a₂ − Ref₂ a₂ (file comment),
/// without the twin's rotation (the wrong-basin test needs no more).
template <class T>
Vec2T<T> mirror_twin_position(const RigidMotionT<T>& x, const MirrorLineT<T>& self_line,
                              const MirrorLineT<T>& other_line) {
  const Mat2T<T> Ref1 = reflection_matrix(self_line.u);
  const Mat2T<T> Ref2 = reflection_matrix(other_line.u);
  const Vec2T<T> c = other_line.a - Ref2 * other_line.a;  // τ(0)
  return self_line.a + Ref1 * Vec2T<T>(x.p + x.R * c - self_line.a);
}

/// The twin T' = σ_self ∘ T ∘ τ_other (file comment): `self_line` is L₁ in frame 1, `other_line` L₂ in
/// frame 2.
template <class T>
RigidMotionT<T> mirror_twin_motion(const RigidMotionT<T>& x, const MirrorLineT<T>& self_line,
                                   const MirrorLineT<T>& other_line) {
  const Mat2T<T> Ref1 = reflection_matrix(self_line.u);
  const Mat2T<T> Ref2 = reflection_matrix(other_line.u);
  RigidMotionT<T> out;
  out.R = Ref1 * x.R * Ref2;
  out.p = mirror_twin_position(x, self_line, other_line);
  return out;
}

/// The same twin built from robot 2's side: robot 1's tags, seen in frame 2 (T⁻¹(r_n)), reflected across
/// L₂, then the motion inverted back: T'' = (τ ∘ T⁻¹ ∘ σ)⁻¹. Equal to mirror_twin_motion (file comment);
/// kept so that the tests can check that equality exactly.
template <class T>
RigidMotionT<T> mirror_twin_motion_from_other_side(const RigidMotionT<T>& x, const MirrorLineT<T>& self_line,
                                                   const MirrorLineT<T>& other_line) {
  // T⁻¹(y) = Rᵀ(y − p).
  const Mat2T<T> Rt = x.R.transpose();
  const Mat2T<T> Ref1 = reflection_matrix(self_line.u);
  const Mat2T<T> Ref2 = reflection_matrix(other_line.u);
  // S = τ ∘ T⁻¹ ∘ σ:  y ↦ a₂ + Ref₂(Rᵀ(a₁ + Ref₁(y − a₁) − p) − a₂).
  const Mat2T<T> S_lin = Ref2 * Rt * Ref1;
  const Vec2T<T> S_off =
      other_line.a + Ref2 * Vec2T<T>(Rt * Vec2T<T>(self_line.a - Ref1 * self_line.a - x.p) - other_line.a);
  // S⁻¹(y) = S_linᵀ (y − S_off)   (S_lin is a rotation).
  RigidMotionT<T> out;
  out.R = S_lin.transpose();
  out.p = Vec2T<T>(T(0), T(0)) - out.R * S_off;
  return out;
}

/// Squared range ‖p + R r_m − r_n‖² (3.7) in the rotation-matrix form (field operations only).
template <class T>
T squared_tag_range(const RigidMotionT<T>& x, const Vec2T<T>& r_n, const Vec2T<T>& r_m) {
  const Vec2T<T> d = x.p + x.R * r_m - r_n;
  return d(0) * d(0) + d(1) * d(1);
}

// ---------------------------------------------------------------------------------------------
// double API on relative states x = [p; ψ]

/// Why a layout has or has no isolated twin (file comment).
enum class TwinAvailability {
  exists,               ///< both robots' tags collinear: one twin per pose
  single_tag,           ///< a robot with one tag: continuous ambiguity, no isolated twin
  self_not_collinear,   ///< ≥ 3 own tags not on a line: no reflection keeps the own ranges
  other_not_collinear,  ///< ≥ 3 tags of the other robot not on a line: the mirror image is not a pose
};

/// The two tag lines of a layout, when the twin exists.
struct TwinStructure {
  TwinAvailability availability = TwinAvailability::single_tag;
  MirrorLineT<double> self_line{Vec2::Zero(), Vec2::UnitX()};   ///< L₁ in frame 1
  MirrorLineT<double> other_line{Vec2::Zero(), Vec2::UnitX()};  ///< L₂ in frame 2
  bool exists() const { return availability == TwinAvailability::exists; }
  std::string describe() const;
};

/// Relative tolerance of the collinearity test of a robot's tags in double: a tag counts as on the line
/// of the first two when its distance to it is ≤ 1e-9 × the layout's extent. Two tags are always exactly
/// collinear; exact predicates for ≥ 3 tags are in the verify layer (tests/core/twin_exact_test.cpp re-checks in rationals).
inline constexpr double kTwinCollinearityTolerance = 1e-9;

/// The tag lines of `layout` (self = the estimating robot), or why there is no twin.
TwinStructure twin_structure(const TagLayout& layout);

/// The twin pose x' of x (ψ' wrapped to (−π, π]); requires ts.exists().
RelState mirror_twin(const RelState& x, const TwinStructure& ts);
/// The twin of x for `layout`, or nullopt when the layout has none.
std::optional<RelState> mirror_twin(const RelState& x, const TagLayout& layout);

/// J = ∂x'/∂x of the twin map: [Ref₁, Ref₁ R(ψ)[1]× (a₂ − Ref₂ a₂); 0, −1]; a twin's covariance is J P Jᵀ.
Mat3 J_mirror_twin_x(const RelState& x, const TwinStructure& ts);

/// ‖p − p'‖: how far the twin's position is from the truth (m); 0 when there is no twin.
double twin_position_distance(const RelState& x, const TwinStructure& ts);

/// Wrong basin: the estimate's position is strictly nearer the twin of the truth than the truth,
/// ‖p̂ − p'‖ < ‖p̂ − p‖. Never true when the layout has no twin or the twin coincides with the truth.
bool in_wrong_basin(const Vec2& p_hat, const RelState& truth, const TwinStructure& ts);

/// The truth's position and its twin's, for the wrong-basin test of several estimates of one truth
/// (the twin is built once); in_wrong_basin(p̂, truth, ts) is `BasinTest(truth, R(ψ), ts).wrong(p̂)`.
class BasinTest {
 public:
  /// `R` = rotation(truth(2)), when the caller has it.
  BasinTest(const RelState& truth, const Mat2& R, const TwinStructure& ts)
      : p_(truth.head<2>()), exists_(ts.exists()),
        p_twin_(exists_ ? mirror_twin_position(RigidMotionT<double>{p_, R}, ts.self_line, ts.other_line) : p_) {}
  bool wrong(const Vec2& p_hat) const {
    return exists_ && (p_hat - p_twin_).squaredNorm() < (p_hat - p_).squaredNorm();
  }

 private:
  Vec2 p_;
  bool exists_;
  Vec2 p_twin_;
};

}  // namespace relsafe
