#include "skelsym/skeleton/key_graph.h"

#include "skelsym/skeleton/skeleton_paths.h"

namespace skelsym {

KeyGraph key_graph(const SkeletonGraph& g) {
  check_skeleton_graph(g);
  const int n = g.num_nodes();
  const auto adj = adjacency_lists(g);

  KeyGraph k;
  k.degree.resize(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) {
    const int d = static_cast<int>(adj[v].size());
    k.degree[v] = d;
    if (d == 0) k.isolated_nodes.push_back(v);
    if (d == 1) k.end_nodes.push_back(v);
    if (d >= 3) k.junctions.push_back(v);
    if (d == 1 || d >= 3) k.key_nodes.push_back(v);
  }
  k.node_branch.assign(static_cast<std::size_t>(n), -1);

  // Walks from `start` through `first` along degree-2 nodes until a key node (or `start`
  // again, for a pure cycle).
  auto walk = [&](int start, int first) {
    Branch b;
    b.from = start;
    b.nodes = {start};
    int prev = start, cur = first;
    while (true) {
      b.nodes.push_back(cur);
      b.length += edge_length(g, prev, cur);
      if (k.degree[cur] != 2 || cur == start) break;
      const int next = adj[cur][0] == prev ? adj[cur][1] : adj[cur][0];
      prev = cur;
      cur = next;
    }
    b.to = cur;
    return b;
  };
  auto add = [&](Branch b) {
    const int id = static_cast<int>(k.branches.size());
    for (std::size_t i = 1; i + 1 < b.nodes.size(); ++i) k.node_branch[b.nodes[i]] = id;
    k.branches.push_back(std::move(b));
  };

  for (int s : k.key_nodes)
    for (int first : adj[s]) {
      Branch b = walk(s, first);
      // Each chain is found from both of its ends; keep one.
      if (b.to < b.from) continue;
      if (b.to == b.from && b.nodes[1] > b.nodes[b.nodes.size() - 2]) continue;
      add(std::move(b));
    }
  // Components made only of degree-2 nodes are cycles that no key node reaches.
  for (int v = 0; v < n; ++v)
    if (k.degree[v] == 2 && k.node_branch[v] == -1) {
      bool on_branch = false;
      for (const Branch& b : k.branches)
        if (b.from == v && b.to == v) on_branch = true;
      if (on_branch) continue;
      add(walk(v, adj[v][0]));  // adj ascending: towards the smaller neighbour
    }

  k.num_components = connected_components(g).count;
  k.num_loops = g.num_edges() - n + k.num_components;
  k.total_length = total_edge_length(g);
  return k;
}

}  // namespace skelsym
