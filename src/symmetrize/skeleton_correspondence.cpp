#include "skelsym/symmetrize/skeleton_correspondence.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <utility>

#include "skelsym/core/exceptions.h"
#include "skelsym/skeleton/key_graph.h"
#include "skelsym/skeleton/skeleton_paths.h"

namespace skelsym {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Order-preserving partial matching of the junctions of two branches (sequence alignment).
// ja, jb: indices into the branches of candidate junctions (ascending); partner: earlier matches.
std::vector<std::pair<int, int>> align_junctions(const std::vector<int>& A, const std::vector<int>& B,
                                                 const std::vector<int>& ja, const std::vector<int>& jb,
                                                 const std::vector<double>& ratio_a,
                                                 const std::vector<double>& ratio_b,
                                                 const std::vector<int>& degree, const std::vector<int>& partner,
                                                 const CorrespondenceOptions& opt) {
  const int n = static_cast<int>(ja.size()), m = static_cast<int>(jb.size());
  std::vector<char> in_b(partner.size(), 0), in_a(partner.size(), 0);
  for (const int j : jb) in_b[B[j]] = 1;
  for (const int i : ja) in_a[A[i]] = 1;
  auto gap_a = [&](int i) {  // leaving A[ja[i]] unmatched
    const int p = partner[A[ja[i]]];
    return p >= 0 && in_b[p] ? kInf : opt.gap_cost;
  };
  auto gap_b = [&](int j) {
    const int p = partner[B[jb[j]]];
    return p >= 0 && in_a[p] ? kInf : opt.gap_cost;
  };
  auto match = [&](int i, int j) {
    const int u = A[ja[i]], v = B[jb[j]];
    if (partner[u] >= 0 || partner[v] >= 0) return partner[u] == v ? 0.0 : kInf;
    return std::abs(degree[u] - degree[v]) + std::abs(ratio_a[ja[i]] - ratio_b[jb[j]]) / opt.ratio_tolerance;
  };
  std::vector<std::vector<double>> D(n + 1, std::vector<double>(m + 1, kInf));
  std::vector<std::vector<char>> how(n + 1, std::vector<char>(m + 1, 0));
  D[0][0] = 0;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= m; ++j) {
      if (i > 0 && D[i - 1][j] + gap_a(i - 1) < D[i][j]) D[i][j] = D[i - 1][j] + gap_a(i - 1), how[i][j] = 1;
      if (j > 0 && D[i][j - 1] + gap_b(j - 1) < D[i][j]) D[i][j] = D[i][j - 1] + gap_b(j - 1), how[i][j] = 2;
      if (i > 0 && j > 0 && D[i - 1][j - 1] + match(i - 1, j - 1) < D[i][j])
        D[i][j] = D[i - 1][j - 1] + match(i - 1, j - 1), how[i][j] = 3;
    }
  std::vector<std::pair<int, int>> out;
  if (!(D[n][m] < kInf)) return out;  // contradictory earlier matches: keep only the ends
  for (int i = n, j = m; i > 0 || j > 0;) {
    if (how[i][j] == 3) {
      out.emplace_back(ja[i - 1], jb[j - 1]);
      --i, --j;
    } else if (how[i][j] == 1) {
      --i;
    } else {
      --j;
    }
  }
  std::reverse(out.begin(), out.end());
  return out;
}

}  // namespace

std::vector<double> chain_arclength(const SkeletonGraph& g, const std::vector<int>& chain) {
  std::vector<double> s(chain.size(), 0.0);
  for (std::size_t i = 1; i < chain.size(); ++i) s[i] = s[i - 1] + edge_length(g, chain[i - 1], chain[i]);
  return s;
}

Vec3 point_at_ratio(const SkeletonGraph& g, const std::vector<int>& chain, double ratio, int* edge,
                    double* edge_fraction) {
  return point_at_ratio(g, chain, chain_arclength(g, chain), ratio, edge, edge_fraction);
}

Vec3 point_at_ratio(const SkeletonGraph& g, const std::vector<int>& chain, const std::vector<double>& s, double ratio,
                    int* edge, double* edge_fraction) {
  if (chain.empty()) throw InvalidInput("point_at_ratio: empty chain");
  if (s.size() != chain.size()) throw InvalidInput("point_at_ratio: arc length of another chain");
  if (chain.size() == 1) {
    if (edge) *edge = 0;
    if (edge_fraction) *edge_fraction = 0;
    return g.positions.row(chain[0]).transpose();
  }
  const double target = std::clamp(ratio, 0.0, 1.0) * s.back();
  // The first edge (i, i+1) with s[i+1] >= target, the last one if none: a binary search over
  // s[1 .. n-2], as the mirror asks this once per vertex.
  const auto inner_end = s.end() - 1;
  const int i = static_cast<int>(std::lower_bound(s.begin() + 1, inner_end, target) - (s.begin() + 1));
  const double len = s[i + 1] - s[i];
  const double f = len > 0 ? std::clamp((target - s[i]) / len, 0.0, 1.0) : 0.0;
  if (edge) *edge = i;
  if (edge_fraction) *edge_fraction = f;
  return (1 - f) * g.positions.row(chain[i]).transpose() + f * g.positions.row(chain[i + 1]).transpose();
}

SkeletonCorrespondence match_skeleton_sides(const SkeletonGraph& g, const std::vector<int>& backbone,
                                            const std::vector<EndNodePair>& input_pairs,
                                            const CorrespondenceOptions& opt) {
  if (opt.ratio_tolerance <= 0 || opt.gap_cost < 0)
    throw InvalidInput("correspondence options: ratio_tolerance must be > 0 and gap_cost >= 0");
  const int N = g.num_nodes();
  const HangingSubtrees h = hanging_subtrees(g, backbone);  // validates the path
  const KeyGraph kg = key_graph(g);
  for (const auto& p : input_pairs)
    for (const int e : {p.a_node, p.b_node})
      if (e < 0 || e >= N || kg.degree[e] != 1 || h.path_position[e] >= 0)
        throw InvalidInput("pair node " + std::to_string(e) + " is not an end node off the backbone");

  SkeletonCorrespondence c;
  c.backbone = backbone;
  c.role.assign(N, NodeRole::Unused);
  c.node_chain.assign(N, -1);
  c.node_ratio.assign(N, 0.0);
  c.centre_root.assign(N, -1);
  for (const int v : backbone) c.role[v] = NodeRole::Centre, c.centre_root[v] = v;

  // Branch of each end node: from its joining node on P out to the end node.
  auto branch_of = [&](int e) { return shortest_path(g, h.joining_node[e], e); };

  // Greedy order: shortest branch pair first (SIS §5.1).
  std::vector<int> order(input_pairs.size());
  std::iota(order.begin(), order.end(), 0);
  std::vector<double> total(input_pairs.size());
  for (std::size_t k = 0; k < input_pairs.size(); ++k)
    total[k] = h.distance_to_path[input_pairs[k].a_node] + h.distance_to_path[input_pairs[k].b_node];
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return total[x] < total[y]; });

  std::vector<int> partner(N, -1);  // matched junctions (and chain ends), both directions
  for (const int k : order) {
    EndNodePair pair = input_pairs[k];
    std::vector<int> A = branch_of(pair.a_node), B = branch_of(pair.b_node);
    if (A.empty() || B.empty()) {
      c.warnings.push_back("pair " + std::to_string(pair.a_node) + "-" + std::to_string(pair.b_node) +
                           " skipped: an end node does not reach the backbone");
      continue;
    }
    // A stem shared by both branches (hind legs through a pelvis) is centre, not a side.
    std::size_t common = 0;
    while (common + 1 < A.size() && common + 1 < B.size() && A[common + 1] == B[common + 1]) ++common;
    const int stem_root = A[0];
    for (std::size_t i = 1; i <= common; ++i) {
      if (c.role[A[i]] != NodeRole::Unused && c.role[A[i]] != NodeRole::Centre) break;
      c.role[A[i]] = NodeRole::Centre, c.centre_root[A[i]] = stem_root;
    }
    A.erase(A.begin(), A.begin() + static_cast<long>(common));
    B.erase(B.begin(), B.begin() + static_cast<long>(common));
    bool overlap = false;
    {
      std::vector<char> inA(N, 0);
      for (std::size_t i = 1; i < A.size(); ++i) inA[A[i]] = 1;
      for (std::size_t i = 1; i < B.size(); ++i) overlap = overlap || inA[B[i]];
    }
    if (overlap) {
      c.warnings.push_back("pair " + std::to_string(pair.a_node) + "-" + std::to_string(pair.b_node) +
                           " skipped: its branches overlap (a loop in the skeleton)");
      continue;
    }
    // Orientation: a branch that runs into side-B chains of earlier pairs is side B.
    int votes = 0;
    for (std::size_t i = 1; i < A.size(); ++i) votes += c.role[A[i]] == NodeRole::SideB ? 1 : c.role[A[i]] == NodeRole::SideA ? -1 : 0;
    for (std::size_t i = 1; i < B.size(); ++i) votes += c.role[B[i]] == NodeRole::SideA ? 1 : c.role[B[i]] == NodeRole::SideB ? -1 : 0;
    if (votes > 0) std::swap(A, B), std::swap(pair.a_node, pair.b_node);
    const int pair_index = static_cast<int>(c.pairs.size());
    c.pairs.push_back(pair);
    c.joins.push_back({A[0], B[0]});

    // Junctions strictly between the joining node and the end node, and their position ratios
    // (distance to the end node over the branch length).
    const std::vector<double> sa = chain_arclength(g, A), sb = chain_arclength(g, B);
    std::vector<double> ra(A.size()), rb(B.size());
    for (std::size_t i = 0; i < A.size(); ++i) ra[i] = sa.back() > 0 ? (sa.back() - sa[i]) / sa.back() : 0;
    for (std::size_t i = 0; i < B.size(); ++i) rb[i] = sb.back() > 0 ? (sb.back() - sb[i]) / sb.back() : 0;
    std::vector<int> ja, jb;
    for (std::size_t i = 1; i + 1 < A.size(); ++i) if (kg.degree[A[i]] >= 3) ja.push_back(static_cast<int>(i));
    for (std::size_t i = 1; i + 1 < B.size(); ++i) if (kg.degree[B[i]] >= 3) jb.push_back(static_cast<int>(i));
    std::vector<std::pair<int, int>> anchors{{0, 0}};
    for (const auto& m : align_junctions(A, B, ja, jb, ra, rb, kg.degree, partner, opt)) anchors.push_back(m);
    anchors.emplace_back(static_cast<int>(A.size()) - 1, static_cast<int>(B.size()) - 1);

    for (std::size_t q = 1; q + 1 < anchors.size(); ++q) {
      const int u = A[anchors[q].first], v = B[anchors[q].second];
      if (partner[u] < 0) c.junction_pairs.push_back({u, v});
      partner[u] = v, partner[v] = u;
    }
    partner[pair.a_node] = pair.b_node, partner[pair.b_node] = pair.a_node;

    // Chains between consecutive anchors. A chain already made by an earlier pair is reused.
    int parent = -1;
    for (std::size_t q = 0; q + 1 < anchors.size(); ++q) {
      MatchedChain ch;
      ch.a.assign(A.begin() + anchors[q].first, A.begin() + anchors[q + 1].first + 1);
      ch.b.assign(B.begin() + anchors[q].second, B.begin() + anchors[q + 1].second + 1);
      const int owner_a = c.node_chain[ch.a[1]], owner_b = c.node_chain[ch.b[1]];
      if (owner_a >= 0 || owner_b >= 0) {
        // Shared with an earlier pair (same matched anchors): keep the earlier chain.
        parent = owner_a >= 0 ? owner_a : owner_b;
        continue;
      }
      ch.length_a = path_length(g, ch.a);
      ch.length_b = path_length(g, ch.b);
      ch.pair = pair_index;
      ch.parent = parent;
      const int id = static_cast<int>(c.chains.size());
      const std::vector<double> ca = chain_arclength(g, ch.a), cb = chain_arclength(g, ch.b);
      for (std::size_t i = 1; i < ch.a.size(); ++i) {
        c.role[ch.a[i]] = NodeRole::SideA, c.node_chain[ch.a[i]] = id;
        c.node_ratio[ch.a[i]] = ca.back() > 0 ? ca[i] / ca.back() : 1.0;
      }
      for (std::size_t i = 1; i < ch.b.size(); ++i) {
        c.role[ch.b[i]] = NodeRole::SideB, c.node_chain[ch.b[i]] = id;
        c.node_ratio[ch.b[i]] = cb.back() > 0 ? cb[i] / cb.back() : 1.0;
      }
      c.chains.push_back(std::move(ch));
      parent = id;
    }
  }
  if (c.pairs.empty()) throw InvalidInput("no usable end-node pair: nothing to symmetrize");
  for (int v = 0; v < N; ++v)
    if (c.role[v] == NodeRole::Unused) c.unused_nodes.push_back(v);
  return c;
}

}  // namespace skelsym
