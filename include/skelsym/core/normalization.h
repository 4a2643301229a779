#pragma once
/// \file
/// The similarity that maps a shape into the unit cube and back. Every σ default of the
/// papers assumes unit-cube units (SIS §4.1): normalize on entry, map outputs back on exit.

#include <cmath>

#include <Eigen/Core>

#include "skelsym/core/exceptions.h"
#include "skelsym/core/types.h"

namespace skelsym {

/// x_unit = (x - offset) * scale. Uniform scale, so angles and length ratios are kept.
struct Normalization {
  Vec3 offset = Vec3::Zero();  ///< minimum corner of the bounding box, input units
  double scale = 1.0;          ///< 1 / longest bounding-box side

  [[nodiscard]] Vec3 to_unit(const Vec3& x) const { return (x - offset) * scale; }
  [[nodiscard]] Vec3 from_unit(const Vec3& u) const { return u / scale + offset; }
  /// A length in unit-cube units expressed in input units.
  [[nodiscard]] double length_from_unit(double l) const { return l / scale; }
  [[nodiscard]] double length_to_unit(double l) const { return l * scale; }

  /// Applies to every row of a #P by 3 matrix.
  [[nodiscard]] MatX3d to_unit(const MatX3d& P) const {
    return (P.rowwise() - offset.transpose()) * scale;
  }
  [[nodiscard]] MatX3d from_unit(const MatX3d& P) const {
    return (P / scale).rowwise() + offset.transpose();
  }
};

/// The normalization that fits the points `P` (#P by 3) into [0,1]^3, longest side to 1,
/// anchored at the minimum corner.
/// \throw InvalidInput when P is empty or all points coincide (no scale can be defined).
inline Normalization unit_cube_normalization(const MatX3d& P) {
  if (P.rows() == 0) throw InvalidInput("cannot normalize an empty point set");
  const Vec3 lo = P.colwise().minCoeff().transpose();
  const Vec3 hi = P.colwise().maxCoeff().transpose();
  const double extent = (hi - lo).maxCoeff();
  if (!(extent > 0.0) || !std::isfinite(extent))
    throw InvalidInput("cannot normalize: the points have no extent (all coincide or non-finite)");
  Normalization n;
  n.offset = lo;
  n.scale = 1.0 / extent;
  return n;
}

/// Length of the bounding-box diagonal of `P` (0 for an empty set).
inline double bounding_box_diagonal(const MatX3d& P) {
  if (P.rows() == 0) return 0.0;
  return (P.colwise().maxCoeff() - P.colwise().minCoeff()).norm();
}

}  // namespace skelsym
