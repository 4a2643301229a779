#pragma once
// Input checks shared by the two symmetrization modes (average and copy).
#include <string>

#include "skelsym/core/surface_mesh.h"
#include "skelsym/skeleton/skeleton_graph.h"

namespace skelsym::detail {

/// \throw InvalidInput, the message starting with `who`, for an empty mesh, non-finite
///        coordinates, face indices out of range, a malformed skeleton, or a skeleton whose
///        samples are vertices the mesh does not have (a skeleton of another mesh).
void check_symmetrize_inputs(const SurfaceMesh& mesh, const SkeletonGraph& skeleton, const std::string& who);

}  // namespace skelsym::detail
