#include "skelsym/symmetrize/map_refinement.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Geometry>
#include <string>

#include "../detail/pair_swaps.h"
#include "../detail/parallel.h"
#include "skelsym/core/exceptions.h"

namespace skelsym {
namespace {

constexpr float kUnreached = std::numeric_limits<float>::infinity();

// A weighted graph in compressed rows.
struct Graph {
  std::vector<int> start, to;  // neighbours of v: to[start[v] .. start[v + 1])
  std::vector<double> length;
};

Graph make_graph(int n, const std::vector<std::array<int, 2>>& edges, const MatX3d& V) {
  Graph g;
  g.start.assign(static_cast<std::size_t>(n) + 1, 0);
  for (const auto& e : edges) ++g.start[e[0] + 1], ++g.start[e[1] + 1];
  for (int v = 0; v < n; ++v) g.start[v + 1] += g.start[v];
  g.to.resize(g.start[n]);
  g.length.resize(g.start[n]);
  std::vector<int> fill(g.start.begin(), g.start.end() - 1);
  for (const auto& e : edges) {
    const double l = (V.row(e[0]) - V.row(e[1])).norm();
    g.to[fill[e[0]]] = e[1], g.length[fill[e[0]]++] = l;
    g.to[fill[e[1]]] = e[0], g.length[fill[e[1]]++] = l;
  }
  return g;
}

// The mesh's edges, and its edges plus the diagonal across each edge's two triangles. Shortest
// paths over edges alone overestimate geodesics by up to 15% and in directions fixed by the
// triangulation; the diagonals cut that to a few %, which is what lets distances tell a vertex
// from its neighbour (measured on TOSCA: docs/symmetrize.md).
void mesh_graphs(const SurfaceMesh& mesh, Graph& edges_only, Graph& with_diagonals) {
  const int n = mesh.num_vertices();
  struct HalfEdge {
    std::uint64_t key;
    int opposite;
  };
  std::vector<HalfEdge> h;
  h.reserve(static_cast<std::size_t>(mesh.num_faces()) * 3);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      if (a == b) continue;
      const auto lo = static_cast<std::uint64_t>(std::min(a, b)), hi = static_cast<std::uint64_t>(std::max(a, b));
      h.push_back({lo << 32 | hi, mesh.F(f, (k + 2) % 3)});
    }
  std::sort(h.begin(), h.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.key != y.key ? x.key < y.key : x.opposite < y.opposite;
  });
  std::vector<std::array<int, 2>> edges, diagonals;
  for (std::size_t i = 0; i < h.size();) {
    std::size_t j = i;
    while (j < h.size() && h[j].key == h[i].key) ++j;
    edges.push_back({static_cast<int>(h[i].key >> 32), static_cast<int>(h[i].key & 0xffffffffu)});
    // Only across a manifold edge, between two distinct apexes.
    if (j - i == 2 && h[i].opposite != h[i + 1].opposite) diagonals.push_back({h[i].opposite, h[i + 1].opposite});
    i = j;
  }
  edges_only = make_graph(n, edges, mesh.V);
  diagonals.insert(diagonals.end(), edges.begin(), edges.end());
  with_diagonals = make_graph(n, diagonals, mesh.V);
}

// Single-source shortest paths (Dijkstra) with an indexed binary heap: each vertex is in the
// heap at most once and its key is lowered in place, instead of a queue that collects stale
// copies. The distances are the same (each is the minimum over the same sums). The searches
// are most of the refinement's time (2 × landmarks of them; camel: 0.12 of 0.21 s); this
// heap made the whole refinement 6% faster. Reading keys stored in the heap (a 4-ary heap)
// gained 1–3% more and a breadth-first vertex order lost 6%: the cost is the random reads of
// the distances, not the heap.
void shortest_paths(const Graph& g, int source, std::vector<double>& d, std::vector<int>& heap,
                    std::vector<int>& slot, float* out) {
  const int n = static_cast<int>(g.start.size()) - 1;
  d.assign(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  slot.assign(static_cast<std::size_t>(n), -1);  // position in `heap`, -1 = not in it
  heap.clear();
  auto place = [&](std::size_t i, int v) { heap[i] = v, slot[v] = static_cast<int>(i); };
  auto sift_up = [&](std::size_t i) {
    const int v = heap[i];
    while (i > 0) {
      const std::size_t parent = (i - 1) / 2;
      if (!(d[v] < d[heap[parent]])) break;
      place(i, heap[parent]);
      i = parent;
    }
    place(i, v);
  };
  d[source] = 0;
  heap.push_back(source);
  slot[source] = 0;
  while (!heap.empty()) {
    const int v = heap.front();
    slot[v] = -2;  // settled
    const int last = heap.back();
    heap.pop_back();
    if (!heap.empty()) {  // sift `last` down from the root
      std::size_t i = 0;
      const std::size_t size = heap.size();
      for (;;) {
        std::size_t child = 2 * i + 1;
        if (child >= size) break;
        if (child + 1 < size && d[heap[child + 1]] < d[heap[child]]) ++child;
        if (!(d[heap[child]] < d[last])) break;
        place(i, heap[child]);
        i = child;
      }
      place(i, last);
    }
    const double dv = d[v];
    for (int e = g.start[v]; e < g.start[v + 1]; ++e) {
      const int w = g.to[e];
      const double nd = dv + g.length[e];
      if (!(nd < d[w])) continue;
      d[w] = nd;
      if (slot[w] == -1) {
        heap.push_back(w);
        sift_up(heap.size() - 1);
      } else {
        sift_up(static_cast<std::size_t>(slot[w]));
      }
    }
  }
  for (int v = 0; v < n; ++v) out[v] = std::isfinite(d[v]) ? static_cast<float>(d[v]) : kUnreached;
}

// Vertices within `rings` edge rings of `seed`, in breadth-first order (deterministic).
void rings_around(const Graph& g, int seed, int rings, std::vector<int>& out, std::vector<int>& mark, int stamp) {
  out.clear();
  out.push_back(seed);
  mark[seed] = stamp;
  std::size_t begin = 0;
  for (int r = 0; r < rings; ++r) {
    const std::size_t end = out.size();
    for (std::size_t i = begin; i < end; ++i)
      for (int e = g.start[out[i]]; e < g.start[out[i] + 1]; ++e)
        if (mark[g.to[e]] != stamp) mark[g.to[e]] = stamp, out.push_back(g.to[e]);
    begin = end;
  }
}

struct Candidate {
  double cost;
  int i, k;  // i <= k
};

bool candidate_less(const Candidate& a, const Candidate& b) {
  return a.cost != b.cost ? a.cost < b.cost : a.i != b.i ? a.i < b.i : a.k < b.k;
}

}  // namespace

MapRefinementResult refine_symmetric_map(const SurfaceMesh& mesh, const std::vector<int>& map,
                                         const MapRefinementOptions& opt) {
  const int n = mesh.num_vertices();
  if (static_cast<int>(map.size()) != n)
    throw InvalidInput("refine_symmetric_map: the map has " + std::to_string(map.size()) + " entries, the mesh " +
                       std::to_string(n) + " vertices");
  for (const int m : map)
    if (m < 0 || m >= n) throw InvalidInput("refine_symmetric_map: map entry " + std::to_string(m) + " out of range");
  if (!mesh.V.allFinite())
    throw InvalidInput("refine_symmetric_map: the mesh has non-finite coordinates");
  if ((mesh.F.array() < 0).any() || (mesh.F.array() >= n).any())
    throw InvalidInput("refine_symmetric_map: a face index is out of range");
  if (opt.landmarks < 1 || opt.rings < 0 || opt.leftover_rings < 0 || !(opt.sigma > 0) ||
      opt.descent_steps < 0 || !(opt.descent_radius >= 0) || opt.reference_vertices < 1 ||
      !(opt.max_density_scale >= 1) || opt.candidates_per_vertex < 1 ||
      !(opt.leftover_cost_ratio > 0))
    throw InvalidInput("refine_symmetric_map: an option is out of range (map_refinement.h)");
  double area = 0;
  for (int f = 0; f < mesh.num_faces(); ++f)
    area += 0.5 * (mesh.V.row(mesh.F(f, 1)) - mesh.V.row(mesh.F(f, 0)))
                      .cross(mesh.V.row(mesh.F(f, 2)) - mesh.V.row(mesh.F(f, 0)))
                      .norm();
  if (!(area > 0)) throw InvalidInput("refine_symmetric_map: the mesh has no area");
  const double sigma = opt.sigma * std::sqrt(area);

  // 1. Landmark pairs: farthest-point samples (Euclidean, which is enough to spread them) among
  // the map's mutual pairs; each sample's partner counts as sampled too.
  std::vector<int> mutual;
  for (int v = 0; v < n; ++v)
    if (map[map[v]] == v) mutual.push_back(v);
  if (mutual.empty()) throw InvalidInput("refine_symmetric_map: the map has no mutual pair");
  std::vector<double> nearest(mutual.size(), std::numeric_limits<double>::infinity());
  Vec3 centroid = Vec3::Zero();
  for (const int v : mutual) centroid += mesh.V.row(v).transpose();
  centroid /= static_cast<double>(mutual.size());
  std::vector<std::array<int, 2>> landmark;
  int next = -1;
  double far = -1;
  for (std::size_t i = 0; i < mutual.size(); ++i) {
    const double d = (mesh.V.row(mutual[i]).transpose() - centroid).norm();
    if (d > far) far = d, next = static_cast<int>(i);
  }
  while (static_cast<int>(landmark.size()) < opt.landmarks && next >= 0) {
    const int a = mutual[next], b = map[a];
    landmark.push_back({a, b});
    next = -1, far = 0;
    for (std::size_t i = 0; i < mutual.size(); ++i) {
      const Vec3 p = mesh.V.row(mutual[i]).transpose();
      nearest[i] = std::min({nearest[i], (p - mesh.V.row(a).transpose()).norm(), (p - mesh.V.row(b).transpose()).norm()});
      if (nearest[i] > far) far = nearest[i], next = static_cast<int>(i);
    }
  }
  MapRefinementResult out;
  out.landmarks_sampled = static_cast<int>(landmark.size());

  // 2. Distances from both members of every pair (landmark-major: row 2l from a, 2l + 1 from a').
  Graph edges, graph;
  mesh_graphs(mesh, edges, graph);
  const std::size_t L = landmark.size(), nn = static_cast<std::size_t>(n);
  std::vector<float> from(2 * L * nn);
  detail::parallel_for(2 * L, opt.threads, [&](std::size_t s) {
    std::vector<double> scratch;
    std::vector<int> heap, slot;
    shortest_paths(graph, landmark[s / 2][s % 2], scratch, heap, slot, from.data() + s * nn);
  });

  // 3. Pruning: a pair (a, a') agrees with pair (b, b') when d(a, b) ≈ d(a', b'). The pair
  // that agrees least on average is dropped, again, while that mean exceeds the tolerance.
  auto disagreement = [sigma](double x, double y) {
    return std::isfinite(x) && std::isfinite(y) ? std::abs(x - y) / (0.5 * (x + y) + sigma) : 0.0;
  };
  std::vector<char> alive(L, 1);
  std::size_t kept = L;
  while (kept > std::max<std::size_t>(1, L / 3)) {
    std::size_t worst = L;
    double worst_mean = -1;
    for (std::size_t k = 0; k < L; ++k) {
      if (!alive[k]) continue;
      double sum = 0;
      for (std::size_t l = 0; l < L; ++l)
        if (alive[l] && l != k)
          sum += disagreement(from[2 * k * nn + landmark[l][0]], from[(2 * k + 1) * nn + landmark[l][1]]);
      const double mean = sum / static_cast<double>(kept - 1);
      if (mean > worst_mean) worst_mean = mean, worst = k;
    }
    if (worst_mean <= opt.prune_tolerance) break;
    alive[worst] = 0;
    --kept;
  }
  out.landmarks_kept = static_cast<int>(kept);
  // Vertex-major copy of the kept pairs' distances: D[v][j] from a_j, D[v][K + j] from a'_j, so
  // that a candidate's cost reads two contiguous runs. A landmark a vertex does not reach (another
  // component) is at a distance far beyond any surface path: against a reached one it counts as
  // the largest disagreement (2), against another unreached one as none.
  const std::size_t K = kept;
  const float unreached = static_cast<float>(1e6 * std::sqrt(area));
  std::vector<float> D(2 * K * nn);
  {
    std::size_t j = 0;
    for (std::size_t k = 0; k < L; ++k) {
      if (!alive[k]) continue;
      for (std::size_t v = 0; v < nn; ++v) {
        const float x = from[2 * k * nn + v], y = from[(2 * k + 1) * nn + v];
        D[v * 2 * K + j] = std::isfinite(x) ? x : unreached;
        D[v * 2 * K + K + j] = std::isfinite(y) ? y : unreached;
      }
      ++j;
    }
  }
  std::vector<float>().swap(from);

  // 4. The cost of pairing v with w: the mean weighted disagreement of d(v, a_j) with d(w, a'_j)
  // and of d(v, a'_j) with d(w, a_j). It is symmetric in v and w, so one greedy matching of the
  // candidates gives mutual pairs. Evaluated in float with eight partial sums in a fixed order
  // (the compiler vectorizes it; the same bits on every run): it is most of the refinement's time.
  const float fsigma = static_cast<float>(sigma);
  auto half_cost = [fsigma](const float* x, const float* y, std::size_t count) {
    float acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    std::size_t j = 0;
    for (; j + 8 <= count; j += 8)
      for (int l = 0; l < 8; ++l)
        acc[l] += std::abs(x[j + l] - y[j + l]) / (0.5f * (x[j + l] + y[j + l]) + fsigma);
    for (; j < count; ++j) acc[0] += std::abs(x[j] - y[j]) / (0.5f * (x[j] + y[j]) + fsigma);
    return ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
  };
  auto cost = [&](int v, int w) {
    const float* dv = D.data() + static_cast<std::size_t>(v) * 2 * K;
    const float* dw = D.data() + static_cast<std::size_t>(w) * 2 * K;
    return static_cast<double>(half_cost(dv, dw + K, K) + half_cost(dv + K, dw, K)) /
           static_cast<double>(2 * K);
  };
  // Where each vertex's search is centred: its current image, or with `descent_steps` the
  // local minimum of the cost reached from there by steps to the cheapest neighbour, so that
  // the neighbourhood searched is not fixed in edges (a dense mesh's 3 rings are a small
  // patch).
  std::vector<int> centre(map);
  if (opt.descent_steps > 0) {
    const double reach = opt.descent_radius * std::sqrt(area);
    detail::parallel_chunks(nn, 1024, opt.threads, [&](std::size_t begin, std::size_t end) {
      for (std::size_t q = begin; q < end; ++q) {
        const int v = static_cast<int>(q);
        int c = map[v];
        double cc = cost(v, c);
        for (int step = 0; step < opt.descent_steps; ++step) {
          int next = c;
          double nc = cc;
          for (int e = edges.start[c]; e < edges.start[c + 1]; ++e) {
            const int w = edges.to[e];
            const double x = cost(v, w);
            if (x < nc || (x == nc && w < next && next != c)) nc = x, next = w;
          }
          if (next == c || (mesh.V.row(next) - mesh.V.row(map[v])).norm() > reach) break;
          c = next, cc = nc;
        }
        centre[v] = c;
      }
    });
  }
  std::vector<int> mate(nn, -1), best(map);
  std::vector<Candidate> first_candidates;  // the first matching's, by increasing cost
  std::vector<double> best_cost(nn, std::numeric_limits<double>::infinity());
  // Candidates of the vertices `who` among those within `rings` of their search centre that
  // `allowed` accepts; `best` keeps each vertex's cheapest. With `allowed` (the left-overs'
  // round) a pair must also be near what its two vertices had in the first round.
  auto match = [&](const std::vector<int>& who, int rings, const std::vector<char>* allowed) {
    const bool leftover = allowed != nullptr;
    std::vector<std::vector<Candidate>> per(who.size());
    // Chunks of 1024: each has a mark array as large as the mesh.
    detail::parallel_chunks(who.size(), 1024, opt.threads, [&](std::size_t begin, std::size_t end) {
      std::vector<int> ring, mark(nn, -1);
      for (std::size_t q = begin; q < end; ++q) {
        const int v = who[q];
        rings_around(edges, centre[v], rings, ring, mark, static_cast<int>(q));
        double lowest = std::numeric_limits<double>::infinity();
        for (const int w : ring) {
          if (allowed && !(*allowed)[w]) continue;
          const double c = cost(v, w);
          if (!std::isfinite(c)) continue;
          // A left-over pair is taken only if it is nearly as good as what both had.
          if (leftover && c > opt.leftover_cost_ratio * std::max(best_cost[v], best_cost[w]))
            continue;
          per[q].push_back({c, std::min(v, w), std::max(v, w)});
          if (c < lowest) lowest = c, best[v] = w;
        }
        if (!leftover) best_cost[v] = lowest;
        // Only the cheapest `candidates_per_vertex` go into the matching: on a dense mesh a wide
        // neighbourhood has thousands, and sorting them all cost more than the rest of the
        // refinement (michael1 refined to 100k vertices: 22 s).
        auto& list = per[q];
        const std::size_t keep = static_cast<std::size_t>(std::max(1, opt.candidates_per_vertex));
        if (list.size() > keep) {
          std::nth_element(list.begin(), list.begin() + static_cast<long>(keep - 1), list.end(),
                           candidate_less);
          list.resize(keep);
        }
      }
    });
    std::vector<Candidate> all;
    for (const auto& p : per) all.insert(all.end(), p.begin(), p.end());
    std::sort(all.begin(), all.end(), candidate_less);
    for (const Candidate& c : all)
      if (mate[c.i] < 0 && mate[c.k] < 0) mate[c.i] = c.k, mate[c.k] = c.i;
    if (!leftover && opt.swap_rounds > 0) first_candidates = std::move(all);
  };
  // The rings are given for a mesh of `reference_vertices` vertices; a denser mesh gets as many
  // more as cover the same patch of surface (mean edge against that mesh's: 2A / (√3 n) is the
  // squared edge of a regular triangulation of area A with n vertices).
  double edge_sum = 0;
  for (int v = 0; v < n; ++v)
    for (int e = edges.start[v]; e < edges.start[v + 1]; ++e) edge_sum += edges.length[e];
  const double mean_edge = edges.to.empty() ? 0.0 : edge_sum / static_cast<double>(edges.to.size());
  const double reference_edge =
      std::sqrt(2.0 * area / (std::sqrt(3.0) * std::max(1, opt.reference_vertices)));
  const double density =
      mean_edge > 0 ? std::clamp(reference_edge / mean_edge, 1.0, opt.max_density_scale) : 1.0;
  auto scaled = [density](int rings) { return static_cast<int>(std::lround(rings * density)); };
  out.rings = scaled(opt.rings);
  out.leftover_rings = scaled(opt.leftover_rings);
  std::vector<int> everyone(nn);
  for (int v = 0; v < n; ++v) everyone[v] = v;
  match(everyone, out.rings, nullptr);
  // The vertices left over are matched among themselves over a wider neighbourhood.
  std::vector<int> left;
  std::vector<char> free(nn, 0);
  for (int v = 0; v < n; ++v)
    if (mate[v] < 0) left.push_back(v), free[v] = 1;
  const std::vector<int> first_best = best;
  if (!left.empty() && out.leftover_rings > 0) match(left, out.leftover_rings, &free);
  // Pair swaps (detail/pair_swaps.h): the greedy matching takes the cheapest pairs first, and
  // a vertex whose good partners are gone by its turn takes a worse one. k runs over i's
  // `swap_candidates` cheapest candidates of the first matching.
  if (opt.swap_rounds > 0 && !first_candidates.empty()) {
    const detail::SwapCandidates cand = detail::swap_candidates(
        nn, first_candidates, static_cast<std::size_t>(std::max(1, opt.swap_candidates)));
    std::vector<int> order(nn);
    for (int v = 0; v < n; ++v) order[static_cast<std::size_t>(v)] = v;
    detail::swap_pairs(
        mate, order, cand, [&](int v) { return mate[static_cast<std::size_t>(v)] >= 0; }, cost,
        [](int, int, int, int) { return true; }, opt.swap_rounds);
  }
  // Left-overs whose old partners are left over too keep their old pair.
  for (int v = 0; v < n; ++v)
    if (mate[v] < 0 && mate[map[v]] < 0 && map[map[v]] == v) mate[v] = map[v], mate[map[v]] = v;
  out.map.resize(nn);
  int violations = 0;
  for (int v = 0; v < n; ++v) {
    // Still unmatched: the cheapest image of the first round (a one-way entry).
    out.map[v] = mate[v] >= 0 ? mate[v] : first_best[v];
    if (out.map[v] != map[v]) ++out.changed;
  }
  for (int v = 0; v < n; ++v)
    if (out.map[out.map[v]] != v) ++violations;
  out.involution_violation = static_cast<double>(violations) / n;
  return out;
}

}  // namespace skelsym
