#pragma once
/// \file
/// The key-node graph of a skeleton (NOTES "The skeleton graph"): end nodes and junctions,
/// joined by branches that keep their polyline of skeleton nodes. SIS Table 1 counts backbone
/// candidates as C(K, 2) over these K key nodes.

#include <vector>

#include "skelsym/skeleton/skeleton_graph.h"

namespace skelsym {

/// A maximal chain of degree-2 nodes between two key nodes (or around a pure cycle).
struct Branch {
  int from = -1;           ///< key node the chain starts at
  int to = -1;             ///< key node it ends at; == from for a loop through one node
  std::vector<int> nodes;  ///< from .. to inclusive, consecutive nodes share an edge
  double length = 0.0;     ///< sum of Euclidean edge lengths along `nodes`, input units
};

/// End nodes, junctions and branches of a skeleton graph.
struct KeyGraph {
  std::vector<int> degree;          ///< #N number of incident edges per node
  std::vector<int> end_nodes;       ///< degree 1, ascending
  std::vector<int> junctions;       ///< degree >= 3, ascending
  std::vector<int> key_nodes;       ///< end_nodes ∪ junctions, ascending
  std::vector<int> isolated_nodes;  ///< degree 0, ascending (a single-node skeleton lands here)

  /// Every edge lies on exactly one branch. Order: by `from` ascending, then by the id of the
  /// first node after `from`; a chain is listed once, from its smaller key node (for a chain
  /// from a key node back to itself, in the direction whose second node is smaller). Branches
  /// of pure cycles (components without key nodes) come last, one per cycle, from and to its
  /// smallest node id, which is *not* added to `key_nodes` (it has degree 2).
  std::vector<Branch> branches;
  /// #N branch index of each degree-2 node (interior of exactly one branch); -1 for key and
  /// isolated nodes (and for the chosen start node of a pure cycle).
  std::vector<int> node_branch;

  int num_components = 0;  ///< connected components, isolated nodes included
  int num_loops = 0;       ///< cyclomatic number E − N + C (0 for a forest)
  double total_length = 0.0;  ///< sum of all edge lengths (= sum of branch lengths)

  [[nodiscard]] int num_key_nodes() const { return static_cast<int>(key_nodes.size()); }
};

/// Builds the key-node graph of `g`.
/// \throw InvalidInput if `g` is malformed (see `check_skeleton_graph`).
KeyGraph key_graph(const SkeletonGraph& g);

}  // namespace skelsym
