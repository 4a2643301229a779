#pragma once
// 2-opt moves on a matching of vertices into mirror pairs, shared by the symmetric map's
// pairing (symmetrize.cpp) and its geodesic refinement (map_refinement.cpp). Both build their
// pairs greedily, cheapest first, and a vertex whose good partners are gone by its turn takes
// a worse one; two pairs {i, j} and {k, l} then become {i, k} and {j, l} wherever that lowers
// their summed cost. Every pair stays a pair, so the map is as much of an involution as it
// was.

#include <algorithm>
#include <cstddef>
#include <limits>
#include <vector>

namespace skelsym::detail {

/// Each vertex's swap candidates: to[start[v] .. start[v + 1]) with the pair costs beside them.
struct SwapCandidates {
  std::vector<int> start, to;
  std::vector<double> cost;
};

/// From candidate pairs {c.i, c.k} with cost c.cost (any type with those members), each listed
/// once: both ends get the other as a candidate, in the order given, at most `per_vertex` each.
template <class Pair>
SwapCandidates swap_candidates(std::size_t num_vertices, const std::vector<Pair>& pairs,
                               std::size_t per_vertex = std::numeric_limits<std::size_t>::max()) {
  SwapCandidates s;
  s.start.assign(num_vertices + 1, 0);
  std::vector<std::size_t> seen(num_vertices, 0);
  for (const Pair& c : pairs) {
    if (c.i == c.k) continue;
    for (const int v : {c.i, c.k})
      if (seen[static_cast<std::size_t>(v)] < per_vertex)
        ++seen[static_cast<std::size_t>(v)], ++s.start[static_cast<std::size_t>(v) + 1];
  }
  for (std::size_t v = 0; v < num_vertices; ++v) s.start[v + 1] += s.start[v];
  s.to.resize(static_cast<std::size_t>(s.start[num_vertices]));
  s.cost.resize(s.to.size());
  std::vector<int> fill(s.start.begin(), s.start.end() - 1);
  for (const Pair& c : pairs) {
    if (c.i == c.k) continue;
    for (const auto& [v, w] : {std::pair<int, int>{c.i, c.k}, std::pair<int, int>{c.k, c.i}}) {
      int& at = fill[static_cast<std::size_t>(v)];
      if (at < s.start[static_cast<std::size_t>(v) + 1])
        s.cost[static_cast<std::size_t>(at)] = c.cost, s.to[static_cast<std::size_t>(at++)] = w;
    }
  }
  return s;
}

/// Rounds of swaps on `mate` (mate[v] is v's partner where `paired(v)`; a vertex that is its
/// own partner is not moved). `cost(a, b)` is a pair's cost, the same as the candidates' for
/// candidate pairs; `allowed(i, j, k, l)` may refuse a move {i, j}, {k, l} → {i, k}, {j, l}.
/// A round visits, in the order of `vertices`, each vertex whose pair or whose candidates'
/// pairs changed in the round before (all of them in the first), and takes its best move;
/// at most `rounds` rounds. Sequential, so the result does not depend on any thread count.
template <class Paired, class Cost, class Allowed>
void swap_pairs(std::vector<int>& mate, const std::vector<int>& vertices,
                const SwapCandidates& cand, Paired&& paired, Cost&& cost, Allowed&& allowed,
                int rounds) {
  auto ix = [](int v) { return static_cast<std::size_t>(v); };
  const std::size_t nv = mate.size();
  std::vector<double> pair_cost(nv, 0.0);  // cost(v, mate[v]), kept up to date
  for (const int v : vertices)
    if (paired(v)) pair_cost[ix(v)] = cost(v, mate[ix(v)]);
  std::vector<char> dirty(nv, 1), next(nv, 0);
  for (int round = 0; round < rounds; ++round) {
    bool swapped = false;
    std::fill(next.begin(), next.end(), 0);
    for (const int i : vertices) {
      if (!dirty[ix(i)] || !paired(i)) continue;
      const int j = mate[ix(i)];
      if (j == i) continue;  // on the mirror plane: its own partner
      double best_gain = 0.0;
      int best_k = -1;
      for (int a = cand.start[ix(i)]; a < cand.start[ix(i) + 1]; ++a) {
        const int k = cand.to[ix(a)];
        if (k == j || !paired(k)) continue;
        const int l = mate[ix(k)];
        if (l == k || l == i || l == j) continue;
        const double gain = pair_cost[ix(i)] + pair_cost[ix(k)] - cand.cost[ix(a)] - cost(j, l);
        if (gain > best_gain && allowed(i, j, k, l)) best_gain = gain, best_k = k;
      }
      if (best_k < 0) continue;
      const int k = best_k, l = mate[ix(k)];
      mate[ix(i)] = k, mate[ix(k)] = i, mate[ix(j)] = l, mate[ix(l)] = j;
      pair_cost[ix(i)] = pair_cost[ix(k)] = cost(i, k);
      pair_cost[ix(j)] = pair_cost[ix(l)] = cost(j, l);
      swapped = true;
      for (const int x : {i, j, k, l}) {
        next[ix(x)] = 1;
        for (int a = cand.start[ix(x)]; a < cand.start[ix(x) + 1]; ++a)
          next[ix(cand.to[ix(a)])] = 1;
      }
    }
    if (!swapped) break;
    dirty.swap(next);
  }
}

}  // namespace skelsym::detail
