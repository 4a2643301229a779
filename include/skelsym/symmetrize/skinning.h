#pragma once
/// \file
/// Skinning a surface to skeleton bones: per-vertex bone weights (each vertex associated with
/// its heaviest bone, SIS §5) and linear blend skinning with bones that stretch along their
/// axis and scale perpendicular to it (the "scaled" bones of SIS §5.2).

#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "skelsym/core/types.h"
#include "skelsym/skeleton/bones.h"
#include "skelsym/skeleton/skeleton_graph.h"

namespace skelsym {

/// Parameters of `bone_weights`.
struct SkinningOptions {
  /// Falloff exponent of the inverse-distance weights between a vertex and the bones near its
  /// skeleton node: w_j ∝ (d_min / d_j)^p. Larger = sharper joints.
  double falloff = 4.0;
  /// Rounds of neighbour averaging of the weights over the mesh, which removes the seams of
  /// the skeleton's vertex-to-node assignment.
  int smoothing_rounds = 3;
  /// Weights below this are dropped (and the rest renormalized), to keep the matrix sparse.
  double min_weight = 0.01;
  /// Threads for the vertices' distances to their bones (0 = all hardware threads); each
  /// vertex is computed alone, so the weights are the same for any count.
  int threads = 0;
};

/// Per-vertex bone weights.
struct BoneWeights {
  Eigen::SparseMatrix<double, Eigen::RowMajor> W;  ///< #V by #bones, rows sum to 1
  std::vector<int> heaviest;  ///< #V the bone with the largest weight
  Eigen::VectorXd rigidity;   ///< #V the largest weight: 1 = moved by one bone only
  std::vector<int> vertex_node;  ///< #V the skeleton node each vertex was assigned to
};

/// Skeleton node of every vertex: from `skeleton.samples` when it covers the vertex, else the
/// nearest node.
std::vector<int> vertex_nodes(const SkeletonGraph& skeleton, const MatX3d& V);

/// Bone weights of the surface (V, F) for the bones of `skeleton`.
/// \throw InvalidInput when there are no bones or the sizes disagree.
BoneWeights bone_weights(const MatX3d& V, const MatX3i& F, const SkeletonGraph& skeleton, const BoneSet& bones,
                         const SkinningOptions& options = {});

/// An affine bone transform T(x) = origin' + M (x − origin).
struct BoneTransform {
  Vec3 origin = Vec3::Zero();
  Vec3 new_origin = Vec3::Zero();
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  [[nodiscard]] Vec3 apply(const Vec3& x) const { return new_origin + M * (x - origin); }
};

/// The transform taking bone (p0, p1) to (q0, q1): rotation of the axis onto the new axis,
/// stretch |q1 − q0| / |p1 − p0| along it, and `perpendicular_scale` across it.
BoneTransform stretch_bone(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1,
                           double perpendicular_scale = 1.0);

/// Linear blend skinning: x_i' = Σ_j W_ij T_j(x_i).
MatX3d blend(const MatX3d& V, const BoneWeights& weights, const std::vector<BoneTransform>& transforms);

}  // namespace skelsym
