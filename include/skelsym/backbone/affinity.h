#pragma once
/// \file
/// Node and edge affinities of the reflective end-node self-matching about a candidate
/// backbone P (SIS §4.1, with the readings of NOTES.md).
///
/// Everything is measured in unit-cube units: the skeleton's `normalization` maps its
/// positions (input coordinates) into the unit cube the σ defaults assume.

#include <array>
#include <vector>

#include <Eigen/Core>

#include "skelsym/matching/graph_matching.h"
#include "skelsym/skeleton/key_graph.h"
#include "skelsym/skeleton/skeleton_graph.h"
#include "skelsym/skeleton/skeleton_paths.h"

namespace skelsym {

/// Parameters of K_p and K_e. Defaults are the paper's (§6), except where a field says so.
struct AffinityOptions {
  double sigma_b = 0.04;   ///< σ_b, joining-position tolerance along P, unit-cube units
  double sigma_l = 0.3;    ///< σ_l, tolerance of the relative branch-length difference d_l
  double sigma_s = 0.0;    ///< σ_s, SDF tolerance, unit-cube units; 0 means γ (mean |Δsdf| over end-node pairs)
  double sigma_d = 0.2;    ///< σ_d, tolerance of the path-length difference D_d of K_e
  double cutoff = 2.0;     ///< a difference beyond cutoff·σ makes two end nodes unmatchable (SIS: 2)
  double self_affinity = 0.2;  ///< K_p(i, i) of an end node off P (A.2)
  int knn = 6;             ///< k of the end-node kNN graph by skeleton geodesic distance (NOTES: min(n−1, 6))
  /// Deviation from A.1.a (0 = the paper): two end nodes of one hanging sub-tree may still match
  /// when their paths to P part within this distance of P (unit-cube units) — hind legs that
  /// reach the spine through a short pelvis stem. Measured effect: docs/backbone.md.
  double max_stem = 0.0;
  /// Deviation (0 = off, the paper): tolerance σ_r of a fourth similarity term, the taper
  /// profile d_r of the two branches from their joining positions on P to the tips. A branch's
  /// profile is its skeleton radius averaged in `profile_bins` arc-length bins, divided by the
  /// mean of its outer half, so that a uniformly thicker limb has the same profile (thickness
  /// is the SDF term's job); d_r is the mean over bins of the relative difference. It separates
  /// a tail, whose branch starts in the thick rump when P leaves the spine through a leg, from
  /// a leg of the same length and tip thickness (docs/backbone.md).
  double sigma_r = 0.0;
  int profile_bins = 4;
  /// Deviation (0 = off, the paper): two end nodes whose mean SDF differ by this relative
  /// amount or more, |s_i − s_j| / (s_i + s_j), cannot match. The paper's cut-off 2σ_s = 2γ is
  /// absolute, and γ (the mean difference over all end-node pairs) is inflated by a thick head
  /// or tail, so that it lets an ear match a muzzle 1.6–2.4 times thicker (docs/backbone.md).
  double max_sdf_relative_difference = 0.0;
  /// Deviation (0 = off, the paper): mirror order at star junctions. Where a cluster of
  /// junctions (joined by branches shorter than their radius) has at least this many branches
  /// leaving it, and their directions lie in a plane, the skeleton itself says nothing about
  /// which of them face each other: every pairing has the same geodesics (the libigl
  /// octopus's eight arms). When P runs through such a star, two of its end nodes may match
  /// only if their branches are mirror images in the branches' cyclic order about P's two
  /// branches (positions a + b ≡ 2p mod m, for P's branch p or the other one). The order, not
  /// the angles, is used: exit angles are irregular where the branches leave a thick body.
  int star_min_branches = 0;
  /// A star is planar when the smallest principal share of its unit branch directions is
  /// below this (an even spread in 3D has 1/3; the octopus has 0.06).
  double star_flatness = 0.15;
  /// A branch's direction is read where it first leaves this many cluster radii from the
  /// cluster's centre (or at its far end).
  double star_exit_radii = 1.5;
  /// Exits closer than this in angle (degrees) have no reliable order; they may take each
  /// other's place, and may match each other (left and right legs seen edge-on, when the
  /// mirror is the star's own plane).
  double star_tie_degrees = 15.0;
};

/// A planar star junction (AffinityOptions::star_min_branches).
struct StarJunction {
  std::vector<int> nodes;     ///< skeleton nodes of the cluster: its junctions and the short branches between them
  std::vector<int> exits;     ///< per leaving branch, its first node outside the cluster, in cyclic order
  std::vector<int> tie;       ///< per exit, its tie group: consecutive exits closer than star_tie_degrees share one
  std::vector<int> end_exit;  ///< #n per end node, the index into `exits` of the branch it lies beyond
};

/// What does not depend on the candidate path: end nodes, their geodesic distances, SDF, the
/// kNN graph. Built once per skeleton.
struct EndNodeContext {
  const SkeletonGraph* skeleton = nullptr;  ///< the skeleton (must outlive the context)
  KeyGraph key;                             ///< its key-node graph (branches, key nodes, loops)
  std::vector<int> end_nodes;               ///< #n skeleton node ids, ascending
  std::vector<int> index_of_node;           ///< #N index into end_nodes, or -1
  Eigen::MatrixXd geodesic;                 ///< #n by #n skeleton distances, unit-cube units
  std::vector<std::array<int, 2>> knn_edges;  ///< kNN graph edges {i, j}, i < j, end-node indices
  Eigen::VectorXd sdf;                      ///< #n mean SDF per end node, unit-cube units (NaN unknown)
  double gamma = 0.0;                       ///< γ: mean |sdf_i − sdf_j| over end-node pairs
  double scale = 1.0;                       ///< input → unit-cube length factor
  // Precomputed for the per-candidate score, so that no candidate searches the skeleton:
  /// #n by #N: ShortestPathTree::parent from each end node (the path end_nodes[i] → v is v,
  /// parent[v], ..., end_nodes[i]; the same path as shortest_path(skeleton, end_nodes[i], v)).
  std::vector<std::vector<int>> end_node_parent;
  std::vector<int> adjacency_begin;         ///< #N+1: CSR of the skeleton's sorted adjacency lists
  std::vector<int> adjacency;               ///< 2·#edges neighbour ids
  std::vector<std::vector<double>> branch_edge_length;  ///< per key-graph branch, its edges' lengths, unit-cube units
  std::vector<StarJunction> stars;          ///< planar star junctions (empty unless star_min_branches > 0)
  [[nodiscard]] int n() const { return static_cast<int>(end_nodes.size()); }
  /// Slot of the edge {u, v} in `adjacency` (from u's side), or -1.
  [[nodiscard]] int edge_slot(int u, int v) const {
    for (int s = adjacency_begin[static_cast<std::size_t>(u)]; s < adjacency_begin[static_cast<std::size_t>(u) + 1]; ++s)
      if (adjacency[static_cast<std::size_t>(s)] == v) return s;
    return -1;
  }
};

/// \throw InvalidInput if the skeleton has fewer than 2 end nodes or is disconnected.
EndNodeContext make_end_node_context(const SkeletonGraph& skeleton, const AffinityOptions& options = {});

/// K_p about one candidate path.
struct NodeAffinity {
  Eigen::MatrixXd K;           ///< #n by #n node affinity K_p(i, i'), symmetric
  std::vector<char> on_path;   ///< #n end node lies on P (it then matches only itself, with 1)
  HangingSubtrees split;       ///< the skeleton split at P (joining positions, l_iP, sub-trees)
  /// Number of mirror-order variants about P (star_min_branches): a reflection at a star fixes
  /// one of P's two exits there, both only when they face each other, so a star where they do
  /// not has two readings. 2^(such stars P runs through), at most 8; 1 without.
  int star_variants = 1;
};

/// K_p(i, i') for all end-node pairs about `path` (skeleton node ids, consecutive ones adjacent):
/// similarity c(i,i') of joining positions (d_b), branch lengths (d_l) and SDF (d_s) with the 2σ
/// cut-offs; 0 for two end nodes of one hanging sub-tree (A.1.a) and, for 2D skeletons, on the
/// same side of P (A.1.b) or out of mirror order at a star junction P runs through; 1 for end
/// nodes on P with themselves, `self_affinity` for the others. `star_variant` (below
/// star_variants) picks, per such star, the exit of P the reflection fixes (bit k: the k-th
/// star's second exit).
NodeAffinity node_affinity(const EndNodeContext& ctx, const std::vector<int>& path,
                           const AffinityOptions& options = {}, int star_variant = 0);

/// The quadratic assignment for `K` (from node_affinity): K_p on W's diagonal, and between kNN
/// edges (i,j) → (i',j') the edge affinity K_e = c_d / N_E when both node affinities are non-zero
/// and D_d < cutoff·σ_d.
MatchingProblem matching_problem(const EndNodeContext& ctx, const Eigen::MatrixXd& K,
                                 const AffinityOptions& options = {});

}  // namespace skelsym
