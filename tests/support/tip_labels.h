#pragma once
// Tip labels written as rules on a model's own geometry, independent of the skeletonizer
// ("the highest part is the top of the head"), for tests that check end nodes and pairs.

#include <algorithm>
#include <functional>

#include "skelsym/core/normalization.h"
#include "skelsym/core/surface_mesh.h"

namespace skelsym::test {

/// The centroid of the vertices whose `score` is within 3% of the bounding-box diagonal of the
/// best one. A centroid rather than the single extreme vertex, so that a long flat part (a
/// shoe's sole) is labelled at its middle.
inline Vec3 extreme_region(const SurfaceMesh& m, const std::function<double(const Vec3&)>& score) {
  double best = -1e300;
  for (int i = 0; i < m.num_vertices(); ++i) best = std::max(best, score(m.V.row(i).transpose()));
  const double band = 0.03 * bounding_box_diagonal(m.V);
  Vec3 sum = Vec3::Zero();
  int n = 0;
  for (int i = 0; i < m.num_vertices(); ++i)
    if (score(m.V.row(i).transpose()) >= best - band) sum += m.V.row(i).transpose(), ++n;
  return sum / n;
}

}  // namespace skelsym::test
