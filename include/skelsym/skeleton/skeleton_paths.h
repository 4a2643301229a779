#pragma once
/// \file
/// Geodesics along a skeleton graph's edges: Dijkstra distances, shortest paths, connected
/// components, the sub-trees hanging from a path (SIS §4.1, A.1.a) and a cycle basis.
///
/// Edge lengths are Euclidean distances between node positions, so everything here works for
/// 3D skeletons and for planar ones (z = 0) alike. Every function checks the nodes and edges
/// once with `check_skeleton_graph`'s rules and throws `InvalidInput` on a malformed graph, so
/// that a bad edge list fails with a message instead of an out-of-range access deep inside a
/// search. Samples, radius and sdf play no part in a search and are not checked here: checking
/// that every sample belongs to one node sorts all of them, and made repeated path queries
/// cost O(#V log #V) each (half of `remove_unused_segments` on a 10k-vertex mesh).

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skelsym/skeleton/skeleton_graph.h"

namespace skelsym {

/// Checks the structural invariants of `g`: finite positions, edge ends in range, no self-loops,
/// no duplicate edges (in either orientation), `samples` empty or of size #N with each list
/// strictly ascending, non-negative and disjoint from the others, `radius` / `sdf` empty or of
/// size #N, `dimension` 2 (then every z = 0) or 3.
/// \param what names the graph in messages (a file path, "skeleton", ...)
/// \throw InvalidInput naming the first violation found.
void check_skeleton_graph(const SkeletonGraph& g, const std::string& what = "skeleton");

/// Per node, its neighbours in ascending id order (the order every search here visits them in,
/// which is what makes the results deterministic).
/// \throw InvalidInput if an edge end is out of range.
std::vector<std::vector<int>> adjacency_lists(const SkeletonGraph& g);

/// Euclidean length of the segment between nodes `a` and `b` (they need not share an edge).
double edge_length(const SkeletonGraph& g, int a, int b);

/// Sum of the edge lengths along `path` (consecutive nodes; 0 for fewer than two nodes).
double path_length(const SkeletonGraph& g, const std::vector<int>& path);

/// Sum of the lengths of all edges.
double total_edge_length(const SkeletonGraph& g);

/// Single-source shortest paths along edges.
struct ShortestPathTree {
  int source = -1;
  std::vector<double> distance;  ///< #N geodesic distance from `source`; +inf if unreachable
  /// #N predecessor on the shortest path from `source`; -1 for the source and unreachable
  /// nodes. Among equally short paths the one through the smaller predecessor id wins.
  std::vector<int> parent;
};

/// Dijkstra from `source`.
/// \throw InvalidInput if the graph is malformed or `source` is out of range.
ShortestPathTree geodesic_distances(const SkeletonGraph& g, int source);

/// All-pairs geodesic distances between the given nodes (typically the key or end nodes).
/// \param nodes k node ids (repeats allowed)
/// \return k by k symmetric matrix, zero diagonal, +inf between different components.
/// \throw InvalidInput if an id is out of range.
Eigen::MatrixXd key_node_distances(const SkeletonGraph& g, const std::vector<int>& nodes);

/// The shortest path from `a` to `b`, both included ({a} when a == b); empty if `b` cannot be
/// reached. Ties between equally long paths follow `ShortestPathTree::parent`, so the answer is
/// the same on every run. On a tree this is the unique path.
/// \throw InvalidInput if an id is out of range.
std::vector<int> shortest_path(const SkeletonGraph& g, int a, int b);

/// Connected components, numbered by their smallest node id (component 0 holds node 0).
struct ConnectedComponents {
  int count = 0;
  std::vector<int> label;  ///< #N component id per node
};

ConnectedComponents connected_components(const SkeletonGraph& g);

/// True for a graph with exactly one component (false for the empty graph).
bool is_connected(const SkeletonGraph& g);

/// What removing a path's nodes leaves behind (SIS §4.1 and A.1.a).
///
/// On a tree every sub-tree touches exactly one path node. On a graph with loops a sub-tree may
/// touch several; it then "hangs" from the first of them in path order (`subtree_root`), while
/// each node's joining position is still the path node reached first by its shortest walk to the
/// path (multi-source Dijkstra from all path nodes; ties go to the earlier path position).
struct HangingSubtrees {
  std::vector<int> path;            ///< the path, as given
  std::vector<double> path_arclength;  ///< #path cumulative length along the path from path[0]
  std::vector<int> path_position;   ///< #N index into `path`, or -1 for nodes off the path

  int num_subtrees = 0;
  std::vector<int> subtree;         ///< #N sub-tree id, or -1 for path nodes
  /// #num_subtrees path node each sub-tree hangs from; -1 for a component that never meets the
  /// path (only in a disconnected graph).
  std::vector<int> subtree_root;
  /// #num_subtrees all path nodes adjacent to each sub-tree, in path order (one on a tree).
  std::vector<std::vector<int>> subtree_anchors;

  /// #N joining position: the first path node reached walking from the node towards the path
  /// (itself for path nodes; -1 when unreachable).
  std::vector<int> joining_node;
  /// #N walked length to `joining_node` (l_iP for end nodes; 0 on the path; +inf if unreachable).
  std::vector<double> distance_to_path;

  std::vector<int> end_nodes;       ///< end nodes (degree 1) not on the path, ascending

  /// Distance along the path between the joining positions of `i` and `j` (d_b of SIS §4.1);
  /// +inf if either has none.
  [[nodiscard]] double along_path_distance(int i, int j) const;
};

/// Splits `g` at `path`.
/// \param path distinct node ids, consecutive ones joined by an edge (a single node is allowed)
/// \throw InvalidInput if `path` is empty, repeats a node, leaves the id range or skips an edge.
HangingSubtrees hanging_subtrees(const SkeletonGraph& g, const std::vector<int>& path);

/// A cycle basis: one cycle per edge outside a breadth-first spanning forest, so there are
/// exactly E − N + C of them. Each cycle lists its nodes once, in order around the loop,
/// starting at the forest root side. Meant for reporting loops (the paper assumes trees).
std::vector<std::vector<int>> find_loops(const SkeletonGraph& g);

}  // namespace skelsym
