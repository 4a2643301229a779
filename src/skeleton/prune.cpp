#include "skelsym/skeleton/prune.h"

#include <algorithm>
#include <array>
#include <iterator>
#include <cmath>
#include <limits>
#include <string>
#include <tuple>

#include "skelsym/core/exceptions.h"
#include "skelsym/core/normalization.h"
#include "skelsym/skeleton/skeleton_paths.h"

namespace skelsym {

namespace {

// A mutable view of the graph: nodes die instead of being erased, so ids stay stable while
// edits go on, and one compaction at the end renumbers them.
struct WorkGraph {
  std::vector<std::array<int, 2>> input_edges;
  std::vector<std::vector<int>> adj;  // sorted neighbour lists of live nodes
  std::vector<char> alive;
  std::vector<std::vector<int>> samples;
  MatX3d positions;
  Eigen::VectorXd radius, sdf;

  explicit WorkGraph(const SkeletonGraph& graph)
      : input_edges(graph.edges), adj(adjacency_lists(graph)), alive(graph.num_nodes(), 1),
        samples(graph.samples), positions(graph.positions), radius(graph.radius),
        sdf(graph.sdf) {}

  [[nodiscard]] int degree(int v) const { return static_cast<int>(adj[v].size()); }
  [[nodiscard]] int num_end_nodes() const {
    int c = 0;
    for (std::size_t v = 0; v < adj.size(); ++v) c += alive[v] && adj[v].size() == 1;
    return c;
  }
  void remove_edge(int a, int b) {
    adj[a].erase(std::find(adj[a].begin(), adj[a].end(), b));
    adj[b].erase(std::find(adj[b].begin(), adj[b].end(), a));
  }
  void add_edge(int a, int b) {
    if (a == b || std::binary_search(adj[a].begin(), adj[a].end(), b)) return;
    adj[a].insert(std::lower_bound(adj[a].begin(), adj[a].end(), b), b);
    adj[b].insert(std::lower_bound(adj[b].begin(), adj[b].end(), a), a);
  }
  // Moves v's samples into `into` (sorted merge) and kills v.
  void absorb(int into, int v) {
    if (!samples.empty()) {
      auto& dst = samples[into];
      const auto mid = static_cast<std::ptrdiff_t>(dst.size());
      dst.insert(dst.end(), samples[v].begin(), samples[v].end());
      std::inplace_merge(dst.begin(), dst.begin() + mid, dst.end());
      samples[v].clear();
    }
    alive[v] = 0;
  }
  // Walks from `start` through `first` along degree-2 nodes to the next node of other degree.
  [[nodiscard]] Branch walk(int start, int first) const {
    Branch b;
    b.from = start;
    b.nodes = {start};
    int prev = start, cur = first;
    while (true) {
      b.nodes.push_back(cur);
      b.length += (positions.row(prev) - positions.row(cur)).norm();
      if (degree(cur) != 2 || cur == start) break;
      const int next = adj[cur][0] == prev ? adj[cur][1] : adj[cur][0];
      prev = cur;
      cur = next;
    }
    b.to = cur;
    return b;
  }

  // Writes the live part back into `out`, renumbered in old order; returns old_to_new.
  std::vector<int> compact(SkeletonGraph& out) const {
    const int n = static_cast<int>(alive.size());
    std::vector<int> old_to_new(static_cast<std::size_t>(n), -1);
    int m = 0;
    for (int v = 0; v < n; ++v)
      if (alive[v]) old_to_new[v] = m++;
    MatX3d P(m, 3);
    Eigen::VectorXd R(radius.size() ? m : 0), S(sdf.size() ? m : 0);
    std::vector<std::vector<int>> smp(samples.empty() ? 0 : static_cast<std::size_t>(m));
    for (int v = 0; v < n; ++v) {
      const int w = old_to_new[v];
      if (w < 0) continue;
      P.row(w) = positions.row(v);
      if (R.size()) R[w] = radius[v];
      if (S.size()) S[w] = sdf[v];
      if (!smp.empty()) smp[w] = samples[v];
    }
    // Surviving input edges keep their order; edges created by contraction follow, sorted.
    std::vector<std::array<int, 2>> kept, created;
    for (const auto& e : input_edges)
      if (alive[e[0]] && alive[e[1]] && std::binary_search(adj[e[0]].begin(), adj[e[0]].end(), e[1]))
        kept.push_back(e);
    std::vector<std::array<int, 2>> kept_sorted;
    for (const auto& e : kept) kept_sorted.push_back({std::min(e[0], e[1]), std::max(e[0], e[1])});
    std::sort(kept_sorted.begin(), kept_sorted.end());
    std::vector<std::array<int, 2>> present;
    for (int a = 0; a < n; ++a)
      if (alive[a])
        for (int b : adj[a])
          if (a < b) present.push_back({a, b});
    std::set_difference(present.begin(), present.end(), kept_sorted.begin(), kept_sorted.end(),
                        std::back_inserter(created));
    std::vector<std::array<int, 2>> edges;
    for (const auto& e : kept) edges.push_back({old_to_new[e[0]], old_to_new[e[1]]});
    for (const auto& e : created) edges.push_back({old_to_new[e[0]], old_to_new[e[1]]});

    out.positions = std::move(P);
    out.radius = std::move(R);
    out.sdf = std::move(S);
    out.samples = std::move(smp);
    out.edges = std::move(edges);
    return old_to_new;
  }
};

}  // namespace

void check_prune_options(const PruneOptions& options) {
  if (!(options.min_branch_length >= 0.0))
    throw InvalidInput("prune_short_branches: min_branch_length must be >= 0");
  if (options.min_end_nodes < 2)
    throw InvalidInput("prune_short_branches: min_end_nodes must be >= 2");
}

void check_fork_options(const ForkOptions& options) {
  if (!(options.max_reach_ratio >= 0.0) || !(options.max_digit_ratio >= 0.0))
    throw InvalidInput("collapse_end_forks: max_reach_ratio and max_digit_ratio must be >= 0");
  if (options.min_end_nodes < 2) throw InvalidInput("collapse_end_forks: min_end_nodes must be >= 2");
}

PruneResult prune_short_branches(SkeletonGraph& g, const PruneOptions& options) {
  check_skeleton_graph(g);
  check_prune_options(options);

  WorkGraph w(g);
  PruneResult r;
  r.threshold = options.min_branch_length * bounding_box_diagonal(g.positions);
  r.end_nodes_before = w.num_end_nodes();
  r.end_nodes_after = r.end_nodes_before;
  const int n = g.num_nodes();
  r.old_to_new.resize(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) r.old_to_new[v] = v;
  if (options.only_above_end_nodes > 0 && r.end_nodes_before <= options.only_above_end_nodes)
    return r;
  r.applied = true;

  int ends = r.end_nodes_before;
  while (ends > options.min_end_nodes) {
    Branch best;
    best.length = std::numeric_limits<double>::infinity();
    for (int v = 0; v < n; ++v) {  // ascending: the first of equal lengths wins
      if (!w.alive[v] || w.degree(v) != 1) continue;
      Branch b = w.walk(v, w.adj[v][0]);
      if (w.degree(b.to) >= 3 && b.length < best.length) best = std::move(b);
    }
    if (!(best.length < r.threshold)) break;
    for (std::size_t i = 0; i + 1 < best.nodes.size(); ++i) w.remove_edge(best.nodes[i], best.nodes[i + 1]);
    for (std::size_t i = 0; i + 1 < best.nodes.size(); ++i) {
      w.absorb(best.to, best.nodes[i]);
      r.removed_nodes.push_back(best.nodes[i]);
    }
    r.removed_branches.push_back(std::move(best));
    --ends;
  }
  std::sort(r.removed_nodes.begin(), r.removed_nodes.end());
  r.end_nodes_after = ends;
  if (!r.removed_nodes.empty()) r.old_to_new = w.compact(g);
  return r;
}

ForkResult collapse_end_forks(SkeletonGraph& g, const MatX3d& sample_positions, const ForkOptions& options) {
  check_skeleton_graph(g);
  check_fork_options(options);
  const int n = g.num_nodes();
  ForkResult r;
  r.old_to_new.resize(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) r.old_to_new[v] = v;
  if (options.max_reach_ratio == 0.0 && options.max_digit_ratio == 0.0) return r;
  if (!g.has_samples() || g.radius.size() != n)
    throw InvalidInput("collapse_end_forks: the skeleton needs samples and radii");
  for (const auto& s : g.samples)
    for (const int v : s)
      if (v < 0 || v >= sample_positions.rows()) throw InvalidInput("collapse_end_forks: sample id out of range");

  WorkGraph w(g);
  int ends = w.num_end_nodes();
  // How far the surface of an end branch reaches from its junction, in junction radii. The
  // radius is the input's (the mean distance of the junction's own samples), so that what
  // earlier collapses absorbed does not change later decisions.
  auto reach = [&](const Branch& b) {
    double far = 0.0;
    for (const int v : b.nodes)
      if (v != b.to)
        for (const int s : w.samples[v]) far = std::max(far, (sample_positions.row(s) - w.positions.row(b.to)).norm());
    return g.radius[b.to] > 0.0 ? far / g.radius[b.to] : std::numeric_limits<double>::infinity();
  };
  // The part of the graph beyond junction j away from its neighbour `stem_first`, if it is a
  // tree: its nodes (j excluded) and, per end node in it, the path from that end node to j.
  struct Beyond {
    bool tree = true;
    std::vector<int> nodes;
    std::vector<Branch> tips;
    double depth = 0.0;  // longest tip path
  };
  auto beyond = [&](int j, int stem_first) {
    Beyond out;
    std::vector<int> parent(static_cast<std::size_t>(n), -2);
    std::vector<double> dist(static_cast<std::size_t>(n), 0.0);
    parent[j] = -1;
    parent[stem_first] = j;  // blocked: the stem's side
    std::vector<int> stack;
    for (const int u : w.adj[j])
      if (u != stem_first) parent[u] = j, dist[u] = (w.positions.row(u) - w.positions.row(j)).norm(), stack.push_back(u);
    while (!stack.empty() && out.tree) {
      const int v = stack.back();
      stack.pop_back();
      out.nodes.push_back(v);
      if (w.degree(v) == 1) {
        Branch t{v, j, {}, dist[v]};
        for (int x = v; x != -1; x = parent[x]) t.nodes.push_back(x);
        out.depth = std::max(out.depth, dist[v]);
        out.tips.push_back(std::move(t));
      }
      for (const int u : w.adj[v]) {
        if (u == parent[v]) continue;
        if (parent[u] != -2) {  // reached again: a loop, or the stem's side
          out.tree = false;
          break;
        }
        parent[u] = v;
        dist[u] = dist[v] + (w.positions.row(u) - w.positions.row(v)).norm();
        stack.push_back(u);
      }
    }
    return out;
  };
  auto collapse = [&](int j, Beyond& part) {
    for (const int v : part.nodes)
      for (const int u : std::vector<int>(w.adj[v])) w.remove_edge(v, u);
    for (const int v : part.nodes) {
      w.absorb(j, v);
      r.removed_nodes.push_back(v);
    }
    ends -= static_cast<int>(part.tips.size()) - 1;
    for (Branch& t : part.tips) r.removed_branches.push_back(std::move(t));
    r.collapsed_junctions.push_back(j);
  };
  bool changed = true;
  while (changed) {
    changed = false;
    for (int j = 0; j < n; ++j) {  // ascending: deterministic
      if (!w.alive[j] || w.degree(j) < 3) continue;
      for (const int first : std::vector<int>(w.adj[j])) {
        const Branch stem = w.walk(j, first);
        if (stem.to == j) continue;  // a loop through j
        Beyond part = beyond(j, first);
        if (!part.tree || part.tips.size() < 2) continue;
        // Bumps: the part is only end branches at j (one tip per neighbour of j, so no
        // junction beyond it), each within the blob's radius.
        bool bumps = options.max_reach_ratio > 0.0 && part.tips.size() + 1 == static_cast<std::size_t>(w.degree(j));
        for (const Branch& t : part.tips) bumps = bumps && reach(t) <= options.max_reach_ratio;
        // Digits: the whole part is short against the stem (it may hang from several
        // junctions a hair apart, as a hand whose fingers the skeletonizer split).
        const bool digits = options.max_digit_ratio > 0.0 && part.depth <= options.max_digit_ratio * stem.length;
        if (!bumps && !digits) continue;
        if (ends - static_cast<int>(part.tips.size()) + 1 < options.min_end_nodes) continue;
        collapse(j, part);
        changed = true;
        break;  // j is an end node now
      }
    }
  }
  std::sort(r.removed_nodes.begin(), r.removed_nodes.end());
  if (!r.removed_nodes.empty()) r.old_to_new = w.compact(g);
  return r;
}

ContractResult contract_short_inner_branches(SkeletonGraph& g, const ContractOptions& options) {
  check_skeleton_graph(g);
  if (!(options.min_branch_length >= 0.0))
    throw InvalidInput("contract_short_inner_branches: min_branch_length must be >= 0");
  ContractResult r;
  const int n = g.num_nodes();
  r.threshold = options.min_branch_length * bounding_box_diagonal(g.positions);
  r.old_to_new.resize(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) r.old_to_new[v] = v;
  if (r.threshold <= 0.0) return r;

  WorkGraph w(g);
  std::vector<int> merged_into(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) merged_into[v] = v;
  while (true) {
    Branch best;
    best.length = std::numeric_limits<double>::infinity();
    for (int v = 0; v < n; ++v) {
      if (!w.alive[v] || w.degree(v) < 3) continue;
      for (int first : w.adj[v]) {
        Branch b = w.walk(v, first);
        if (b.to <= v || w.degree(b.to) < 3) continue;  // each inner branch once, from < to
        if (std::tie(b.length, b.from, b.to) < std::tie(best.length, best.from, best.to))
          best = std::move(b);
      }
    }
    if (!(best.length < r.threshold)) break;

    // Arc-length midpoint of the polyline.
    Vec3 mid = w.positions.row(best.from).transpose();
    double walked = 0.0;
    for (std::size_t i = 1; i < best.nodes.size(); ++i) {
      const Vec3 a = w.positions.row(best.nodes[i - 1]).transpose();
      const Vec3 b = w.positions.row(best.nodes[i]).transpose();
      const double l = (b - a).norm();
      if (walked + l >= 0.5 * best.length) {
        const double t = l > 0.0 ? (0.5 * best.length - walked) / l : 0.0;
        mid = a + t * (b - a);
        break;
      }
      walked += l;
    }
    const int keep = best.from, other = best.to;
    if (w.radius.size()) w.radius[keep] = 0.5 * (w.radius[keep] + w.radius[other]);
    if (w.sdf.size()) {
      const double a = w.sdf[keep], b = w.sdf[other];
      w.sdf[keep] = std::isfinite(a) && std::isfinite(b) ? 0.5 * (a + b) : (std::isfinite(a) ? a : b);
    }
    for (std::size_t i = 0; i + 1 < best.nodes.size(); ++i) w.remove_edge(best.nodes[i], best.nodes[i + 1]);
    for (std::size_t i = 1; i < best.nodes.size(); ++i) {
      const int v = best.nodes[i];
      const std::vector<int> nbrs = w.adj[v];
      for (int u : nbrs) {
        w.remove_edge(v, u);
        w.add_edge(keep, u);
      }
      w.absorb(keep, v);
      merged_into[v] = keep;
    }
    w.positions.row(keep) = mid.transpose();
    r.contracted_branches.push_back(std::move(best));
  }
  if (r.contracted_branches.empty()) return r;
  const std::vector<int> compact = w.compact(g);
  for (int v = 0; v < n; ++v) {
    int root = v;
    while (merged_into[root] != root) root = merged_into[root];
    r.old_to_new[v] = compact[root];
  }
  return r;
}

}  // namespace skelsym
