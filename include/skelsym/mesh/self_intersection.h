#pragma once
/// \file
/// Whether a triangle mesh intersects itself (CGAL PMP::does_self_intersect behind a plain
/// function, so that callers and tests need no CGAL).

#include "skelsym/core/surface_mesh.h"

namespace skelsym {

/// \brief Number of pairs of faces that intersect other than along a shared edge or vertex
/// (0 = no self-intersection), counted up to `max_pairs` (0 = count all).
/// \pre indices in [0, #V); faces that CGAL cannot load (non-manifold) are checked as a soup
/// \throw InvalidInput on an out-of-range index.
int count_self_intersections(const SurfaceMesh& mesh, int max_pairs = 0);

}  // namespace skelsym
