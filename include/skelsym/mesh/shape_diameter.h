#pragma once
/// \file
/// Shape diameter function (SDF) \cite shapira2008sdf on chosen faces only.
///
/// SIS §4.1 compares end nodes by the mean SDF of the surface they stand for. CGAL's
/// `sdf_values` computes every face (≈ 0.24 ms per face at 25 rays: 13 s on a 26k-vertex
/// mesh), while backbone detection needs a few hundred faces per end node; this entry point
/// casts rays from the requested faces only, against the whole mesh.

#include <vector>

#include <Eigen/Core>

#include "skelsym/core/surface_mesh.h"

namespace skelsym {

/// What casts the rays. Both cast the same rays and apply the same formula (CGAL's: the mean
/// of the ray lengths within 1.5 median absolute deviations of the median); they can differ
/// only where a ray passes through an edge or a vertex, in which face it is said to hit
/// (measured: 100% of sampled faces within 1e-9 on camel, man and the armadillo, test
/// "the SDF's own ray caster gives CGAL's values face by face").
enum class SdfRayCaster {
  Bvh,       ///< the library's own bounding-volume hierarchy (default; 3.8–4.2× faster at
             ///< 10k–26k vertices, 2.9× at 104k: docs/benchmarks.md)
  CgalAabb,  ///< CGAL's AABB tree, through CGAL's SDF_calculation (the reference)
};

/// Cone of rays cast inwards from a face centroid (CGAL's defaults, those of the SDF paper).
struct SdfOptions {
  double cone_angle_deg = 120.0;  ///< full opening angle of the ray cone (2π/3)
  int rays = 25;                  ///< rays per face
  /// Threads casting the rays (0 = all hardware threads). Each face's value is computed
  /// alone, so the values are the same for any thread count.
  int threads = 0;
  SdfRayCaster ray_caster = SdfRayCaster::Bvh;
};

/// Raw SDF (a length, in the mesh's units) at each face of `faces`: the robust mean of the
/// inward ray lengths. NaN for a face where no ray found an acceptable hit.
/// \param mesh triangle mesh; need not be closed, but rays that escape give no value
/// \param faces face ids into mesh.F
/// \throw InvalidInput if a face id is out of range.
Eigen::VectorXd shape_diameter(const SurfaceMesh& mesh, const std::vector<int>& faces,
                               const SdfOptions& options = {});

}  // namespace skelsym
