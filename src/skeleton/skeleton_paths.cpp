#include "skelsym/skeleton/skeleton_paths.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <utility>

#include "skelsym/core/exceptions.h"

namespace skelsym {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void check_node(const SkeletonGraph& g, int v, const char* what) {
  if (v < 0 || v >= g.num_nodes())
    throw InvalidInput(std::string(what) + ": node id " + std::to_string(v) +
                       " is out of range (the skeleton has " + std::to_string(g.num_nodes()) +
                       " nodes)");
}

// Dijkstra whose priority is (distance, node id), so the pop order never depends on how the
// queue breaks ties internally; `prefer(u, v)` decides between equally short predecessors.
template <typename Prefer>
void dijkstra(const SkeletonGraph& g, const std::vector<std::vector<int>>& adj,
              std::vector<double>& dist, std::vector<int>& parent,
              std::vector<std::pair<double, int>> seeds, Prefer prefer) {
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue(
      std::greater<Item>(), std::move(seeds));
  std::vector<char> done(dist.size(), 0);
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (done[u] || d > dist[u]) continue;
    done[u] = 1;
    for (int v : adj[u]) {
      if (done[v]) continue;
      const double nd = d + edge_length(g, u, v);
      if (nd < dist[v]) {
        dist[v] = nd;
        parent[v] = u;
        queue.emplace(nd, v);
      } else if (nd == dist[v] && parent[v] != -1 && prefer(u, parent[v])) {
        parent[v] = u;
      }
    }
  }
}

}  // namespace

namespace {

// The nodes and edges part of check_skeleton_graph: all a search along the edges relies on.
void check_nodes_and_edges(const SkeletonGraph& g, const std::string& what) {
  const int n = g.num_nodes();
  if (g.dimension != 2 && g.dimension != 3)
    throw InvalidInput(what + ": dimension must be 2 or 3, not " + std::to_string(g.dimension));
  for (int i = 0; i < n; ++i) {
    if (!g.positions.row(i).allFinite())
      throw InvalidInput(what + ": node " + std::to_string(i) + " has a non-finite position");
    if (g.dimension == 2 && g.positions(i, 2) != 0.0)
      throw InvalidInput(what + ": node " + std::to_string(i) +
                         " has z != 0 in a 2D skeleton");
  }
  std::vector<std::pair<int, int>> keys;
  keys.reserve(g.edges.size());
  for (std::size_t e = 0; e < g.edges.size(); ++e) {
    const int a = g.edges[e][0], b = g.edges[e][1];
    if (a < 0 || a >= n || b < 0 || b >= n)
      throw InvalidInput(what + ": edge " + std::to_string(e) + " {" + std::to_string(a) + ", " +
                         std::to_string(b) + "} refers to a node that does not exist (" +
                         std::to_string(n) + " nodes)");
    if (a == b)
      throw InvalidInput(what + ": edge " + std::to_string(e) + " is a self-loop at node " +
                         std::to_string(a));
    keys.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(keys.begin(), keys.end());
  const auto dup = std::adjacent_find(keys.begin(), keys.end());
  if (dup != keys.end())
    throw InvalidInput(what + ": duplicate edge {" + std::to_string(dup->first) + ", " +
                       std::to_string(dup->second) + "}");
}

}  // namespace

void check_skeleton_graph(const SkeletonGraph& g, const std::string& what) {
  check_nodes_and_edges(g, what);
  const int n = g.num_nodes();
  if (!g.samples.empty()) {
    if (static_cast<int>(g.samples.size()) != n)
      throw InvalidInput(what + ": " + std::to_string(g.samples.size()) +
                         " sample lists for " + std::to_string(n) + " nodes");
    std::vector<int> all;
    for (int i = 0; i < n; ++i) {
      const auto& s = g.samples[i];
      for (std::size_t k = 0; k < s.size(); ++k) {
        if (s[k] < 0)
          throw InvalidInput(what + ": node " + std::to_string(i) + " has a negative sample id");
        if (k > 0 && s[k] <= s[k - 1])
          throw InvalidInput(what + ": the sample list of node " + std::to_string(i) +
                             " is not strictly ascending");
      }
      all.insert(all.end(), s.begin(), s.end());
    }
    std::sort(all.begin(), all.end());
    const auto rep = std::adjacent_find(all.begin(), all.end());
    if (rep != all.end())
      throw InvalidInput(what + ": sample " + std::to_string(*rep) +
                         " belongs to more than one node");
  }
  if (g.radius.size() != 0 && g.radius.size() != n)
    throw InvalidInput(what + ": radius has " + std::to_string(g.radius.size()) +
                       " values for " + std::to_string(n) + " nodes");
  for (Eigen::Index i = 0; i < g.radius.size(); ++i)
    if (g.radius[i] < 0.0 || std::isinf(g.radius[i]))
      throw InvalidInput(what + ": node " + std::to_string(i) +
                         " has a negative or infinite radius");
  if (g.sdf.size() != 0 && g.sdf.size() != n)
    throw InvalidInput(what + ": sdf has " + std::to_string(g.sdf.size()) + " values for " +
                       std::to_string(n) + " nodes");
  for (Eigen::Index i = 0; i < g.sdf.size(); ++i)
    if (std::isinf(g.sdf[i]))
      throw InvalidInput(what + ": node " + std::to_string(i) + " has an infinite sdf");
  if (!g.normalization.offset.allFinite() || !std::isfinite(g.normalization.scale) ||
      !(g.normalization.scale > 0.0))
    throw InvalidInput(what + ": normalization needs a finite offset and a positive scale");
}

std::vector<std::vector<int>> adjacency_lists(const SkeletonGraph& g) {
  const int n = g.num_nodes();
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(n));
  for (const auto& e : g.edges) {
    check_node(g, e[0], "adjacency_lists");
    check_node(g, e[1], "adjacency_lists");
    adj[e[0]].push_back(e[1]);
    adj[e[1]].push_back(e[0]);
  }
  for (auto& a : adj) std::sort(a.begin(), a.end());
  return adj;
}

double edge_length(const SkeletonGraph& g, int a, int b) {
  return (g.positions.row(a) - g.positions.row(b)).norm();
}

double path_length(const SkeletonGraph& g, const std::vector<int>& path) {
  double l = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k) l += edge_length(g, path[k - 1], path[k]);
  return l;
}

double total_edge_length(const SkeletonGraph& g) {
  double l = 0.0;
  for (const auto& e : g.edges) l += edge_length(g, e[0], e[1]);
  return l;
}

ShortestPathTree geodesic_distances(const SkeletonGraph& g, int source) {
  check_nodes_and_edges(g, "skeleton");
  check_node(g, source, "geodesic_distances");
  const auto adj = adjacency_lists(g);
  ShortestPathTree t;
  t.source = source;
  t.distance.assign(static_cast<std::size_t>(g.num_nodes()), kInf);
  t.parent.assign(static_cast<std::size_t>(g.num_nodes()), -1);
  t.distance[source] = 0.0;
  dijkstra(g, adj, t.distance, t.parent, {{0.0, source}},
           [](int u, int current) { return u < current; });
  return t;
}

Eigen::MatrixXd key_node_distances(const SkeletonGraph& g, const std::vector<int>& nodes) {
  check_nodes_and_edges(g, "skeleton");
  for (int v : nodes) check_node(g, v, "key_node_distances");
  const auto k = static_cast<Eigen::Index>(nodes.size());
  Eigen::MatrixXd D(k, k);
  for (Eigen::Index i = 0; i < k; ++i) {
    const ShortestPathTree t = geodesic_distances(g, nodes[i]);
    for (Eigen::Index j = 0; j < k; ++j) D(i, j) = t.distance[nodes[j]];
  }
  // Dijkstra from i and from j may sum the same edges in a different order; take one value so
  // that callers can rely on exact symmetry.
  for (Eigen::Index i = 0; i < k; ++i) {
    D(i, i) = 0.0;
    for (Eigen::Index j = i + 1; j < k; ++j) D(j, i) = D(i, j);
  }
  return D;
}

std::vector<int> shortest_path(const SkeletonGraph& g, int a, int b) {
  check_nodes_and_edges(g, "skeleton");
  check_node(g, a, "shortest_path");
  check_node(g, b, "shortest_path");
  const ShortestPathTree t = geodesic_distances(g, a);
  if (!std::isfinite(t.distance[b])) return {};
  std::vector<int> path;
  for (int v = b; v != -1; v = t.parent[v]) path.push_back(v);
  std::reverse(path.begin(), path.end());
  return path;
}

ConnectedComponents connected_components(const SkeletonGraph& g) {
  const auto adj = adjacency_lists(g);
  ConnectedComponents c;
  c.label.assign(static_cast<std::size_t>(g.num_nodes()), -1);
  std::vector<int> stack;
  for (int s = 0; s < g.num_nodes(); ++s) {
    if (c.label[s] != -1) continue;
    c.label[s] = c.count;
    stack.assign(1, s);
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      for (int v : adj[u])
        if (c.label[v] == -1) {
          c.label[v] = c.count;
          stack.push_back(v);
        }
    }
    ++c.count;
  }
  return c;
}

bool is_connected(const SkeletonGraph& g) { return connected_components(g).count == 1; }

double HangingSubtrees::along_path_distance(int i, int j) const {
  const int ji = joining_node.at(static_cast<std::size_t>(i));
  const int jj = joining_node.at(static_cast<std::size_t>(j));
  if (ji < 0 || jj < 0) return kInf;
  return std::abs(path_arclength[path_position[ji]] - path_arclength[path_position[jj]]);
}

HangingSubtrees hanging_subtrees(const SkeletonGraph& g, const std::vector<int>& path) {
  check_nodes_and_edges(g, "skeleton");
  if (path.empty()) throw InvalidInput("hanging_subtrees: the path is empty");
  const int n = g.num_nodes();
  const auto adj = adjacency_lists(g);

  HangingSubtrees h;
  h.path = path;
  h.path_position.assign(static_cast<std::size_t>(n), -1);
  h.path_arclength.assign(path.size(), 0.0);
  for (std::size_t k = 0; k < path.size(); ++k) {
    const int v = path[k];
    check_node(g, v, "hanging_subtrees");
    if (h.path_position[v] != -1)
      throw InvalidInput("hanging_subtrees: node " + std::to_string(v) +
                         " appears twice on the path");
    h.path_position[v] = static_cast<int>(k);
    if (k > 0) {
      const int u = path[k - 1];
      if (!std::binary_search(adj[u].begin(), adj[u].end(), v))
        throw InvalidInput("hanging_subtrees: path nodes " + std::to_string(u) + " and " +
                           std::to_string(v) + " are consecutive but share no edge");
      h.path_arclength[k] = h.path_arclength[k - 1] + edge_length(g, u, v);
    }
  }

  // Sub-trees: flood the off-path nodes, discovering them from the path in path order so that
  // ids follow the path (and a sub-tree's first discovering path node is its earliest anchor).
  h.subtree.assign(static_cast<std::size_t>(n), -1);
  std::vector<int> stack;
  auto flood = [&](int seed, int root) {
    const int id = h.num_subtrees++;
    h.subtree_root.push_back(root);
    h.subtree[seed] = id;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      for (int v : adj[u])
        if (h.path_position[v] == -1 && h.subtree[v] == -1) {
          h.subtree[v] = id;
          stack.push_back(v);
        }
    }
  };
  for (int p : path)
    for (int v : adj[p])
      if (h.path_position[v] == -1 && h.subtree[v] == -1) flood(v, p);
  for (int v = 0; v < n; ++v)
    if (h.path_position[v] == -1 && h.subtree[v] == -1) flood(v, -1);

  h.subtree_anchors.assign(static_cast<std::size_t>(h.num_subtrees), {});
  for (int p : path)
    for (int v : adj[p])
      if (h.path_position[v] == -1) {
        auto& a = h.subtree_anchors[h.subtree[v]];
        if (a.empty() || a.back() != p) a.push_back(p);  // p visited in path order
      }

  // Joining positions: multi-source Dijkstra from every path node, carrying the source label.
  h.distance_to_path.assign(static_cast<std::size_t>(n), kInf);
  h.joining_node.assign(static_cast<std::size_t>(n), -1);
  std::vector<int> parent(static_cast<std::size_t>(n), -1);
  std::vector<std::pair<double, int>> seeds;
  for (int p : path) {
    h.distance_to_path[p] = 0.0;
    seeds.emplace_back(0.0, p);
  }
  // Labels follow parents; resolve a tie towards the predecessor whose label comes earlier on
  // the path, then towards the smaller id.
  auto label_of = [&](int u) {
    while (h.path_position[u] == -1) u = parent[u];
    return u;
  };
  dijkstra(g, adj, h.distance_to_path, parent, std::move(seeds), [&](int u, int current) {
    const int lu = h.path_position[label_of(u)], lc = h.path_position[label_of(current)];
    return lu < lc || (lu == lc && u < current);
  });
  for (int v = 0; v < n; ++v)
    if (std::isfinite(h.distance_to_path[v])) h.joining_node[v] = label_of(v);

  for (int v = 0; v < n; ++v)
    if (adj[v].size() == 1 && h.path_position[v] == -1) h.end_nodes.push_back(v);
  return h;
}

std::vector<std::vector<int>> find_loops(const SkeletonGraph& g) {
  check_nodes_and_edges(g, "skeleton");
  const int n = g.num_nodes();
  const auto adj = adjacency_lists(g);
  std::vector<int> parent(static_cast<std::size_t>(n), -1), depth(static_cast<std::size_t>(n), -1);
  std::vector<int> queue;
  for (int s = 0; s < n; ++s) {
    if (depth[s] != -1) continue;
    depth[s] = 0;
    queue.assign(1, s);
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const int u = queue[head];
      for (int v : adj[u])
        if (depth[v] == -1) {
          depth[v] = depth[u] + 1;
          parent[v] = u;
          queue.push_back(v);
        }
    }
  }
  std::vector<std::vector<int>> loops;
  for (int u = 0; u < n; ++u)
    for (int v : adj[u]) {
      if (v <= u || parent[v] == u || parent[u] == v) continue;  // each non-tree edge once
      std::vector<int> up_u{u}, up_v{v};
      int a = u, b = v;
      while (a != b) {
        if (depth[a] >= depth[b]) {
          a = parent[a];
          up_u.push_back(a);
        } else {
          b = parent[b];
          up_v.push_back(b);
        }
      }
      // up_u ends at the common ancestor; so does up_v: keep it once.
      up_v.pop_back();
      std::vector<int> cycle(up_u.rbegin(), up_u.rend());
      cycle.insert(cycle.end(), up_v.begin(), up_v.end());
      loops.push_back(std::move(cycle));
    }
  return loops;
}

}  // namespace skelsym
