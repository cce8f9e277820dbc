#include "relsafe/core/mirror_twin.hpp"

#include <cmath>

namespace relsafe {
namespace {

/// The line through a robot's tags, or why there is none: a = first tag, u = towards the tag farthest
/// from it; every other tag must lie within tolerance of that line.
TwinAvailability tag_line(const TagMatrix& tags, MirrorLineT<double>& line) {
  if (tags.cols() < 2) return TwinAvailability::single_tag;
  const Vec2 a = tags.col(0);
  Eigen::Index far = 1;
  for (Eigen::Index k = 2; k < tags.cols(); ++k)
    if ((tags.col(k) - a).squaredNorm() > (tags.col(far) - a).squaredNorm()) far = k;
  const Vec2 u = tags.col(far) - a;
  const double len = u.norm();
  if (!(len > 0.0)) return TwinAvailability::single_tag;  // coincident tags (rejected by the loaders)
  for (Eigen::Index k = 1; k < tags.cols(); ++k) {
    const Vec2 w = tags.col(k) - a;
    const double off_line = std::abs(u.x() * w.y() - u.y() * w.x()) / len;
    if (off_line > kTwinCollinearityTolerance * len) return TwinAvailability::self_not_collinear;
  }
  line = {a, u};
  return TwinAvailability::exists;
}

}  // namespace

std::string TwinStructure::describe() const {
  switch (availability) {
    case TwinAvailability::exists: return "both robots' tags are collinear: every pose has one mirror twin";
    case TwinAvailability::single_tag:
      return "a robot carries a single tag: the ranges are invariant under a rotation about it (continuous "
             "ambiguity, no isolated twin)";
    case TwinAvailability::self_not_collinear:
      return "the estimating robot's tags are not collinear: no reflection keeps its ranges (no twin)";
    case TwinAvailability::other_not_collinear:
      return "the other robot's tags are not collinear: its mirror image is not a rigid pose (no twin)";
  }
  return "unknown";
}

TwinStructure twin_structure(const TagLayout& layout) {
  TwinStructure ts;
  const TwinAvailability s = tag_line(layout.self, ts.self_line);
  TwinAvailability o = tag_line(layout.other, ts.other_line);
  if (o == TwinAvailability::self_not_collinear) o = TwinAvailability::other_not_collinear;
  if (s == TwinAvailability::single_tag || o == TwinAvailability::single_tag)
    ts.availability = TwinAvailability::single_tag;
  else if (s != TwinAvailability::exists) ts.availability = s;
  else ts.availability = o;
  return ts;
}

RelState mirror_twin(const RelState& x, const TwinStructure& ts) {
  const RigidMotionT<double> m{x.head<2>(), rotation(x(2))};
  const RigidMotionT<double> t = mirror_twin_motion(m, ts.self_line, ts.other_line);
  RelState out;
  out.head<2>() = t.p;
  out(2) = wrap_angle(std::atan2(t.R(1, 0), t.R(0, 0)));
  return out;
}

std::optional<RelState> mirror_twin(const RelState& x, const TagLayout& layout) {
  const TwinStructure ts = twin_structure(layout);
  if (!ts.exists()) return std::nullopt;
  return mirror_twin(x, ts);
}

Mat3 J_mirror_twin_x(const RelState& x, const TwinStructure& ts) {
  const Mat2 Ref1 = reflection_matrix(ts.self_line.u);
  const Mat2 Ref2 = reflection_matrix(ts.other_line.u);
  const Vec2 c = ts.other_line.a - Ref2 * ts.other_line.a;
  Mat3 J = Mat3::Zero();
  J.topLeftCorner<2, 2>() = Ref1;
  J.block<2, 1>(0, 2) = Ref1 * rotation(x(2)) * unit_skew() * c;
  J(2, 2) = -1.0;
  return J;
}

double twin_position_distance(const RelState& x, const TwinStructure& ts) {
  if (!ts.exists()) return 0.0;
  return (mirror_twin(x, ts).head<2>() - x.head<2>()).norm();
}

bool in_wrong_basin(const Vec2& p_hat, const RelState& truth, const TwinStructure& ts) {
  if (!ts.exists()) return false;
  return BasinTest(truth, rotation(truth(2)), ts).wrong(p_hat);
}

}  // namespace relsafe
