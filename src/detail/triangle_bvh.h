#pragma once
// A bounding-volume hierarchy over a triangle mesh's faces, for the first hit of a ray. Private:
// the shape diameter casts ~10^4 rays per call, and CGAL's AABB tree spent about 4 µs on each
// (the report's two SDFs were 24% of one symmetrization's CPU time on a 10k-vertex mesh); this
// tree stores its boxes and triangles flat, in traversal order (about 1 µs per ray there).
//
// The triangle test is watertight (Woop, Benthin and Wald, "Watertight ray/triangle
// intersection", JCGT 2013): both faces sharing an edge compute the same edge function from
// the same transformed vertices, so a ray through the edge hits at least one of them and never
// slips between them, as it could with a per-triangle barycentric test in floating point.

#include <cstdint>
#include <vector>

#include "skelsym/core/types.h"

namespace skelsym::detail {

class TriangleBvh {
 public:
  /// Indexes the faces of (V, F) that are not degenerate (their edge vectors' cross product is
  /// non-zero) and have finite corners. The corners are copied; the tree does not refer to V
  /// or F afterwards.
  TriangleBvh(const MatX3d& V, const MatX3i& F);

  struct Hit {
    int face = -1;   ///< -1: no face hit
    double t = 0.0;  ///< ray parameter: the hit point is origin + t · direction
  };

  /// The nearest face hit by the ray origin + t · direction, t > 0, other than `skip_face`.
  [[nodiscard]] Hit first_hit(const Vec3& origin, const Vec3& direction, int skip_face) const;

  /// Moves the tree onto new positions V of the same faces F, keeping its structure (its boxes
  /// recomputed bottom-up): for a deformed copy of the mesh, about a tenth of a new tree's cost.
  /// The hits are the same as a new tree's (the boxes only cull), but where the faces that a
  /// new tree would index differ (a face became degenerate, or stopped being so), nothing is
  /// changed and false is returned.
  bool refit(const MatX3d& V, const MatX3i& F);

 private:
  // 32 bytes: boxes in single precision, rounded outwards (the traversal is memory-bound: on
  // a 20k-face mesh the tree does not fit in a core's cache).
  struct Node {
    float lo[3], hi[3];
    std::int32_t
        first;  // leaf: first triangle; inner: index of the second child (the first follows)
    std::int32_t count;  // leaf: number of triangles; inner: 0
  };
  struct Triangle {
    Vec3 a, b, c;  // a leaf's triangles lie side by side
  };
  struct Extents {  // per face: centroid and bounding box (build only)
    std::vector<Vec3> centroid, lo, hi;
  };
  void build(const MatX3d& V, const MatX3i& F, const Extents& ext, std::vector<int>& order,
             int begin, int end, int depth);
  static void set_box(Node& node, const Vec3& lo, const Vec3& hi);

  std::vector<Node> nodes_;
  std::vector<Triangle> tri_;  // triangle corners, in leaf order
  std::vector<int> tri_face_;  // face id of each triangle, in leaf order
};

}  // namespace skelsym::detail
