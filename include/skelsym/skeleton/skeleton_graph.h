#pragma once
/// \file
/// The curve-skeleton graph shared by 3D meshes, 2D shapes and point clouds.
///
/// Nodes carry a position (z = 0 for planar shapes), the ids of the shape samples they stand for
/// (mesh vertices, 2D boundary samples or cloud points), and optional per-node values. Edges are
/// undirected. The graph is usually a tree; loops are allowed and detected (see skeleton_paths.h).

#include <array>
#include <vector>

#include "skelsym/core/normalization.h"
#include "skelsym/core/types.h"

namespace skelsym {

/// A curve skeleton in the input shape's coordinates.
struct SkeletonGraph {
  int dimension = 3;  ///< 3 for surfaces and clouds, 2 for planar shapes (all z = 0)
  MatX3d positions;   ///< #N by 3 node positions, input coordinates
  std::vector<std::array<int, 2>> edges;  ///< undirected edges {a, b}, a < b, no duplicates

  /// Per node, the sorted ids of the shape's samples (e.g. surface vertices) it stands for.
  /// Either empty (no correspondence known) or of size #N; then every sample id of the shape
  /// appears in exactly one node's list.
  std::vector<std::vector<int>> samples;

  Eigen::VectorXd radius;  ///< #N local thickness (mean distance to its samples), or empty
  Eigen::VectorXd sdf;     ///< #N shape diameter function, NaN where not computed, or empty

  /// The unit-cube normalization of the shape this skeleton was extracted from, so that
  /// algorithms with unit-cube parameters can work on it without the shape at hand.
  Normalization normalization;

  [[nodiscard]] int num_nodes() const { return static_cast<int>(positions.rows()); }
  [[nodiscard]] int num_edges() const { return static_cast<int>(edges.size()); }
  [[nodiscard]] bool has_samples() const {
    return !samples.empty() && static_cast<int>(samples.size()) == num_nodes();
  }
};

}  // namespace skelsym
