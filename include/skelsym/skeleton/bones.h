#pragma once
/// \file
/// Bones: the curve skeleton down-sampled into straight segments by Ramer–Douglas–Peucker on
/// each branch of the key-node graph (SIS §5). Skinning and symmetrization work per bone.

#include <vector>

#include "skelsym/skeleton/key_graph.h"
#include "skelsym/skeleton/skeleton_graph.h"

namespace skelsym {

/// One straight bone between two skeleton nodes of the same branch.
struct Bone {
  int from = -1, to = -1;  ///< skeleton node ids (RDP-kept nodes, or the branch's key nodes)
  int branch = -1;         ///< index into KeyGraph::branches
  std::vector<int> nodes;  ///< from .. to inclusive, the skeleton nodes the bone stands for
};

/// The node that tells which part of the skeleton a bone belongs to: its first interior node
/// (bone ends are joints shared with neighbouring bones), or its second node for a one-edge bone.
inline int bone_probe_node(const Bone& b) { return b.nodes.size() > 1 ? b.nodes[1] : b.nodes[0]; }

/// The bones of a skeleton.
struct BoneSet {
  std::vector<Bone> bones;
  /// #N bone of each node that is interior to a bone, or -1 for nodes at bone ends (joints),
  /// which belong to every bone that ends there (see `node_bones`).
  std::vector<int> node_bone;
  std::vector<std::vector<int>> node_bones;  ///< #N every bone whose `nodes` contain the node
};

/// The point of a bone's polyline closest to a query point.
struct BonePoint {
  int segment = 0;       ///< index i of the polyline edge (nodes[i], nodes[i+1])
  double fraction = 0;   ///< position along that edge in [0, 1]
  double distance = 0;   ///< Euclidean distance from the query point
  Vec3 point = Vec3::Zero();
};

/// Closest point of `bone`'s node polyline to `x` (the first of equally close ones).
BonePoint closest_on_bone(const SkeletonGraph& g, const Bone& bone, const Vec3& x);

/// Ramer–Douglas–Peucker on a polyline of skeleton nodes: the indices (into `chain`) kept,
/// always the first and last. A node is kept when it lies farther than `tolerance` (input
/// units) from the segment joining the kept nodes around it.
std::vector<int> simplify_chain(const SkeletonGraph& g, const std::vector<int>& chain, double tolerance);

/// Bones of every branch of `kg`, branch by branch in KeyGraph order, each branch's bones from
/// its `from` end.
/// \param tolerance RDP tolerance, input units
BoneSet skeleton_bones(const SkeletonGraph& g, const KeyGraph& kg, double tolerance);

}  // namespace skelsym
