#pragma once
// The shape diameter with a ray-casting tree the caller keeps: a caller that measures a mesh
// and then a deformed copy of it refits the first tree (TriangleBvh::refit) instead of
// building a second. Private, as TriangleBvh is.

#include <vector>

#include <Eigen/Core>

#include "skelsym/core/surface_mesh.h"
#include "skelsym/mesh/shape_diameter.h"
#include "triangle_bvh.h"

namespace skelsym::detail {

/// shape_diameter(mesh, faces, options) with the library's own ray caster on `bvh`, which must
/// index mesh (built or refitted on its positions); options.ray_caster is not read.
/// \throw InvalidInput if a face id is out of range.
Eigen::VectorXd shape_diameter_with(const TriangleBvh& bvh, const SurfaceMesh& mesh,
                                    const std::vector<int>& faces, const SdfOptions& options);

}  // namespace skelsym::detail
