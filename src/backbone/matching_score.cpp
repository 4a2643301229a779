#include "skelsym/backbone/matching_score.h"

#include <algorithm>
#include <cmath>
#include <tuple>


namespace skelsym {

std::vector<std::array<int, 2>> involutive_pairs(const std::vector<int>& assignment,
                                                 const Eigen::MatrixXd& K) {
  const int n = static_cast<int>(assignment.size());
  std::vector<char> taken(static_cast<std::size_t>(n), 0);
  std::vector<std::array<int, 2>> pairs;
  for (int i = 0; i < n; ++i) {
    const int j = assignment[static_cast<std::size_t>(i)];
    if (j > i && assignment[static_cast<std::size_t>(j)] == i) {
      pairs.push_back({i, j});
      taken[static_cast<std::size_t>(i)] = taken[static_cast<std::size_t>(j)] = 1;
    }
  }
  // Longer cycles: candidate pairs i → assignment[i], best node affinity first.
  std::vector<std::tuple<double, int, int>> rest;
  for (int i = 0; i < n; ++i) {
    const int j = assignment[static_cast<std::size_t>(i)];
    if (j == i || taken[static_cast<std::size_t>(i)] || taken[static_cast<std::size_t>(j)] || !(K(i, j) > 0.0)) continue;
    rest.emplace_back(-K(i, j), std::min(i, j), std::max(i, j));
  }
  std::sort(rest.begin(), rest.end());
  for (const auto& [neg, i, j] : rest) {
    if (taken[static_cast<std::size_t>(i)] || taken[static_cast<std::size_t>(j)]) continue;
    pairs.push_back({i, j});
    taken[static_cast<std::size_t>(i)] = taken[static_cast<std::size_t>(j)] = 1;
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

double unused_segment_penalty(const EndNodeContext& ctx, const std::vector<int>& path,
                              const std::vector<std::array<int, 2>>& pairs,
                              const ScoreOptions& options) {
  // Used edges are marked in both directions' slots of the context's adjacency; the pairs' paths
  // are walked up the end nodes' shortest-path trees (the paths shortest_path would return).
  std::vector<char> used(ctx.adjacency.size(), 0);
  auto mark = [&](int u, int v) {
    const int s = ctx.edge_slot(u, v), t = ctx.edge_slot(v, u);
    if (s >= 0) used[static_cast<std::size_t>(s)] = 1;
    if (t >= 0) used[static_cast<std::size_t>(t)] = 1;
  };
  for (std::size_t k = 1; k < path.size(); ++k) mark(path[k - 1], path[k]);
  for (const auto& pr : pairs) {
    const std::vector<int>& parent = ctx.end_node_parent[static_cast<std::size_t>(pr[0])];
    for (int v = ctx.end_nodes[static_cast<std::size_t>(pr[1])]; parent[static_cast<std::size_t>(v)] != -1; v = parent[static_cast<std::size_t>(v)])
      mark(v, parent[static_cast<std::size_t>(v)]);
  }
  const double h = options.segment_length;
  double penalty = 0.0;
  for (std::size_t bi = 0; bi < ctx.key.branches.size(); ++bi) {
    const Branch& b = ctx.key.branches[bi];
    const std::vector<double>& len = ctx.branch_edge_length[bi];
    double unused = 0.0;
    for (std::size_t k = 1; k < b.nodes.size(); ++k) {
      const int s = ctx.edge_slot(b.nodes[k - 1], b.nodes[k]);
      if (s < 0 || !used[static_cast<std::size_t>(s)]) unused += len[k - 1];
    }
    if (unused <= 0.0) continue;
    const double pieces = std::floor(unused / h);
    const double rest = unused - pieces * h;
    penalty += (pieces * h * h + rest * rest) / (2.0 * options.sigma_p * options.sigma_p);
  }
  return penalty;
}

SelfMatching score_matching(const EndNodeContext& ctx, const std::vector<int>& path,
                            const NodeAffinity& affinity, const MatchingProblem& problem,
                            const std::vector<int>& assignment, const ScoreOptions& options) {
  SelfMatching m;
  m.pairs = involutive_pairs(assignment, affinity.K);
  const int n = ctx.n();
  std::vector<int> involution(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) involution[static_cast<std::size_t>(i)] = i;
  for (const auto& p : m.pairs) {
    involution[static_cast<std::size_t>(p[0])] = p[1];
    involution[static_cast<std::size_t>(p[1])] = p[0];
    m.pair_affinity.push_back(affinity.K(p[0], p[1]));
  }
  for (int i = 0; i < n; ++i)
    if (involution[static_cast<std::size_t>(i)] == i) m.fixed.push_back(i);
  m.J = matching_objective(problem, involution);
  m.penalty = unused_segment_penalty(ctx, path, m.pairs, options);
  m.score = m.J - m.penalty;
  return m;
}

}  // namespace skelsym
