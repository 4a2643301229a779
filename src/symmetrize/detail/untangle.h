#pragma once
// Mesh helpers shared by the symmetrization steps (average mode and extrinsic straightening).
#include <vector>

#include "skelsym/core/types.h"

namespace skelsym::detail {

/// One third of the area of the faces around each vertex.
Eigen::VectorXd vertex_areas(const MatX3d& V, const MatX3i& F);

/// Sorted, unique neighbour lists of the `nv` vertices.
std::vector<std::vector<int>> vertex_adjacency(int nv, const MatX3i& F);

/// Faces whose normal turned by more than 90° from `V0` (faces of `V0` smaller than
/// `min_area` excluded).
std::vector<int> flipped_faces(const MatX3d& V0, const MatX3d& V, const MatX3i& F, double min_area);

/// Moves the vertices of faces flipped from `V0` (and their neighbours) to the average of
/// their neighbours, up to `rounds` times, until none is flipped. Where faces stay flipped,
/// the shape is blended towards `fallback` (if given: a shape of the same mesh without those
/// folds), then, with `restore_reference`, towards `V0` itself: fully at the folds, less over
/// a band of rings around them that widens by two rings per round, up to `rounds` rounds
/// each, keeping the state with the fewest flipped faces. Returns the number of flipped
/// faces before.
int untangle(const MatX3d& V0, MatX3d& V, const MatX3i& F, const std::vector<std::vector<int>>& vadj, int rounds,
             const MatX3d* fallback = nullptr, bool restore_reference = false);

}  // namespace skelsym::detail
