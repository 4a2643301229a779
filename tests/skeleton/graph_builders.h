#pragma once
// Small skeleton graphs built in code, for the skeleton and skeleton_io tests.

#include <initializer_list>
#include <utility>
#include <vector>

#include "skelsym/skeleton/skeleton_graph.h"

namespace skelsym::test {

/// A graph from explicit positions and edges (edges stored as {min, max}).
inline SkeletonGraph make_graph(const std::vector<Vec3>& positions,
                                const std::vector<std::pair<int, int>>& edges) {
  SkeletonGraph g;
  g.positions.resize(static_cast<Eigen::Index>(positions.size()), 3);
  for (std::size_t i = 0; i < positions.size(); ++i)
    g.positions.row(static_cast<Eigen::Index>(i)) = positions[i].transpose();
  for (auto [a, b] : edges) g.edges.push_back({std::min(a, b), std::max(a, b)});
  return g;
}

/// Appends a chain of `count` new nodes from node `from` in direction `dir`, each step `step`
/// long; returns the id of the last new node.
inline int add_chain(SkeletonGraph& g, int from, const Vec3& dir, double step, int count) {
  int prev = from;
  Vec3 p = g.positions.row(from).transpose();
  for (int k = 0; k < count; ++k) {
    p += step * dir.normalized();
    const auto id = static_cast<int>(g.positions.rows());
    g.positions.conservativeResize(id + 1, 3);
    g.positions.row(id) = p.transpose();
    g.edges.push_back({std::min(prev, id), std::max(prev, id)});
    prev = id;
  }
  return prev;
}

/// One node at `p`.
inline SkeletonGraph single_node(const Vec3& p = Vec3::Zero()) { return make_graph({p}, {}); }

/// Gives node i the samples {i} (a trivial partition) when `samples` is empty.
inline void identity_samples(SkeletonGraph& g) {
  g.samples.assign(static_cast<std::size_t>(g.num_nodes()), {});
  for (int i = 0; i < g.num_nodes(); ++i) g.samples[i] = {i};
}

}  // namespace skelsym::test
