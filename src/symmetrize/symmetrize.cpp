#include "skelsym/symmetrize/symmetrize.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <future>
#include <limits>
#include <memory>
#include <optional>
#include <queue>

#include <Eigen/Geometry>

#include "../detail/pair_swaps.h"
#include "../detail/parallel.h"
#include "../detail/point_tree.h"
#include "../detail/shape_diameter_with.h"
#include "../detail/triangle_bvh.h"
#include "detail/check_inputs.h"
#include "detail/skinning_cache.h"
#include "detail/untangle.h"
#include "skelsym/core/exceptions.h"
#include "skelsym/core/stopwatch.h"
#include "skelsym/mesh/shape_diameter.h"
#include "skelsym/skeleton/key_graph.h"
#include "skelsym/skeleton/skeleton_paths.h"
#include "skelsym/symmetrize/skeleton_mirror.h"

namespace skelsym {
namespace {

using detail::flipped_faces;
using detail::untangle;
using detail::vertex_adjacency;
using detail::vertex_areas;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The skeleton with `radius` (mean distance of a node's samples to it) when it had none.
SkeletonGraph with_radius(const SkeletonGraph& g, const MatX3d& V) {
  SkeletonGraph out = g;
  if (out.radius.size() == out.num_nodes() || !out.has_samples()) return out;
  out.radius = Eigen::VectorXd::Zero(out.num_nodes());
  for (int n = 0; n < out.num_nodes(); ++n) {
    double sum = 0;
    for (const int v : out.samples[n]) sum += (V.row(v) - out.positions.row(n)).norm();
    if (!out.samples[n].empty()) out.radius[n] = sum / static_cast<double>(out.samples[n].size());
  }
  return out;
}

double mean_edge_length(const MatX3d& V, const MatX3i& F) {
  double sum = 0;
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) sum += (V.row(F(f, k)) - V.row(F(f, (k + 1) % 3))).norm();
  return F.rows() > 0 ? sum / (3.0 * static_cast<double>(F.rows())) : 1.0;
}

// Chain and side of a bone (-1 for centre and unused bones), from its first owned node.
struct BoneSide {
  int chain = -1;
  bool side_a = true;
};

BoneSide bone_side(const SkeletonCorrespondence& c, const Bone& b) {
  const int probe = bone_probe_node(b);
  if (c.role[probe] != NodeRole::SideA && c.role[probe] != NodeRole::SideB) return {};
  return {c.node_chain[probe], c.role[probe] == NodeRole::SideA};
}

double bone_point_ratio(const SkeletonCorrespondence& c, const Bone& b, int chain, const BonePoint& p) {
  auto ratio = [&](int n) { return c.node_chain[n] == chain ? c.node_ratio[n] : 0.0; };
  const int n0 = b.nodes[p.segment], n1 = b.nodes[std::min<std::size_t>(p.segment + 1, b.nodes.size() - 1)];
  return (1 - p.fraction) * ratio(n0) + p.fraction * ratio(n1);
}

// Per-bone perpendicular scale s_j: partners get the average of their thickness profiles,
// compared bin by bin along the chains' arc-length ratio.
std::vector<double> thickness_scales(const MatX3d& V, const SkeletonGraph& g, const SkeletonCorrespondence& c,
                                     const BoneSet& bones, const BoneWeights& w, int bins, double tolerance) {
  const int nb = static_cast<int>(bones.bones.size());
  const int nc = static_cast<int>(c.chains.size());
  std::vector<double> scale(nb, 1.0);
  // sum[chain][side][bin], count[...]
  std::vector<std::vector<double>> sum(2 * nc, std::vector<double>(bins, 0.0)), cnt = sum;
  for (int v = 0; v < V.rows(); ++v) {
    const Bone& b = bones.bones[w.heaviest[v]];
    const BoneSide bs = bone_side(c, b);
    if (bs.chain < 0) continue;
    const BonePoint p = closest_on_bone(g, b, V.row(v).transpose());
    const double r = bone_point_ratio(c, b, bs.chain, p);
    const int bin = std::clamp(static_cast<int>(r * bins), 0, bins - 1);
    const int row = 2 * bs.chain + (bs.side_a ? 0 : 1);
    sum[row][bin] += p.distance;
    cnt[row][bin] += 1;
  }
  // Chains whose mean thickness differs by less than `tolerance` are left alone.
  std::vector<char> keep(nc, 0);
  for (int ch = 0; ch < nc; ++ch) {
    double ra = 0, rb = 0, na = 0, nb2 = 0;
    for (int k = 0; k < bins; ++k) ra += sum[2 * ch][k], na += cnt[2 * ch][k], rb += sum[2 * ch + 1][k], nb2 += cnt[2 * ch + 1][k];
    if (na > 0 && nb2 > 0) {
      ra /= na, rb /= nb2;
      keep[ch] = std::abs(ra - rb) <= tolerance * 0.5 * (ra + rb);
    }
  }
  for (int j = 0; j < nb; ++j) {
    const Bone& b = bones.bones[j];
    const BoneSide bs = bone_side(c, b);
    if (bs.chain < 0 || keep[bs.chain]) continue;
    double lo = 1, hi = 0;
    for (const int n : b.nodes) {
      const double r = c.node_chain[n] == bs.chain ? c.node_ratio[n] : 0.0;
      lo = std::min(lo, r), hi = std::max(hi, r);
    }
    const int own = 2 * bs.chain + (bs.side_a ? 0 : 1), other = 2 * bs.chain + (bs.side_a ? 1 : 0);
    double r_own = 0, r_other = 0;
    int used = 0;
    for (int k = std::clamp(static_cast<int>(lo * bins), 0, bins - 1);
         k <= std::clamp(static_cast<int>(hi * bins), 0, bins - 1); ++k) {
      if (cnt[own][k] == 0 || cnt[other][k] == 0) continue;
      r_own += sum[own][k] / cnt[own][k];
      r_other += sum[other][k] / cnt[other][k];
      ++used;
    }
    if (used > 0 && r_own > 0) scale[j] = std::clamp(0.5 * (r_own + r_other) / r_own, 0.5, 2.0);
  }
  return scale;
}

// Faces of each pair side's tip region (the last quarter of the branch), at most `max_faces`
// evenly spaced, for the SDF before/after.
std::vector<std::vector<int>> tip_region_faces(const SurfaceMesh& mesh, const SkeletonGraph& g,
                                               const std::vector<int>& vertex_node,
                                               const std::vector<std::vector<int>>& branches, int max_faces) {
  std::vector<std::vector<int>> out(branches.size());
  std::vector<int> region(g.num_nodes(), -1);
  for (std::size_t k = 0; k < branches.size(); ++k) {
    const std::vector<int>& br = branches[k];
    const double len = path_length(g, br);
    double s = 0;
    for (std::size_t i = br.size(); i-- > 1;) {
      region[br[i]] = static_cast<int>(k);
      s += edge_length(g, br[i], br[i - 1]);
      if (s > 0.25 * len) break;
    }
  }
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const int r = region[vertex_node[mesh.F(f, 0)]];
    if (r >= 0) out[r].push_back(f);
  }
  for (auto& faces : out) {
    if (static_cast<int>(faces.size()) <= max_faces) continue;
    std::vector<int> pick;
    for (int i = 0; i < max_faces; ++i) pick.push_back(faces[faces.size() * i / max_faces]);
    faces = pick;
  }
  return out;
}

// The regions' mean SDFs, and the ray-casting tree they were measured with (null when every
// region is empty): the output's measure refits the input's tree instead of building its own.
struct RegionSdf {
  std::vector<double> mean;
  std::unique_ptr<detail::TriangleBvh> tree;
};

// `tree`: the mesh's tree if known (refitted to mesh), else null (then one is built).
RegionSdf region_sdf(const SurfaceMesh& mesh, const std::vector<std::vector<int>>& regions,
                     int threads, std::unique_ptr<detail::TriangleBvh> tree = nullptr) {
  std::vector<int> all;
  for (const auto& r : regions) all.insert(all.end(), r.begin(), r.end());
  RegionSdf result;
  std::vector<double>& out = result.mean;
  out.assign(regions.size(), kNaN);
  if (all.empty()) return result;
  SdfOptions so;
  so.threads = threads;
  if (!tree) tree = std::make_unique<detail::TriangleBvh>(mesh.V, mesh.F);
  const Eigen::VectorXd sdf = detail::shape_diameter_with(*tree, mesh, all, so);
  result.tree = std::move(tree);
  std::size_t at = 0;
  for (std::size_t k = 0; k < regions.size(); ++k) {
    double sum = 0;
    int n = 0;
    for (std::size_t i = 0; i < regions[k].size(); ++i, ++at)
      if (std::isfinite(sdf[static_cast<long>(at)])) sum += sdf[static_cast<long>(at)], ++n;
    if (n > 0) out[k] = sum / n;
  }
  return result;
}

// The visible length of a limb, measured on the surface from its tip inwards: vertices are
// binned by geodesic distance from the tip vertex; along the limb each bin is a ring whose
// area grows with the limb's girth, and where the limb meets the body the ring area jumps. The
// length is the polyline through the ring centroids from the tip to the last ring before that
// jump (so it follows the axis through bends and needs no skeleton). `expected` (the skeleton
// length of the limb) sets the bin width and how far to look.
struct LimbSearchScratch {
  std::vector<double> distance;  // #V, +inf between searches
  std::vector<int> touched;
};

double surface_limb_length(const MatX3d& V, const std::vector<std::vector<int>>& vadj, const Eigen::VectorXd& varea,
                           int tip, double expected, double body_factor, int bins_per_limb,
                           LimbSearchScratch& scratch) {
  if (expected <= 0 || tip < 0) return 0.0;
  const double bin = expected / bins_per_limb;
  const double max_dist = 2.0 * expected;
  const int nb = static_cast<int>(std::ceil(max_dist / bin));
  // A dense distance array (reset over the touched vertices only): the search stays on the
  // limb, but a hash map of its vertices cost a fifth of the search (perf, man.off).
  std::vector<double>& dist = scratch.distance;
  dist.resize(V.rows(), std::numeric_limits<double>::infinity());
  scratch.touched.clear();
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  dist[tip] = 0;
  scratch.touched.push_back(tip);
  q.push({0.0, tip});
  std::vector<double> area(nb, 0.0);
  std::vector<Vec3> centroid(nb, Vec3::Zero());
  // The limb's own ring area: median over the middle of the expected length.
  const int ref_first = bins_per_limb / 4, ref_last = bins_per_limb / 2;
  double limit = -1;
  auto set_limit = [&] {
    std::vector<double> ref;
    for (int b = ref_first; b <= ref_last && b < nb; ++b)
      if (area[b] > 0) ref.push_back(area[b]);
    if (ref.empty()) return false;
    std::nth_element(ref.begin(), ref.begin() + static_cast<long>(ref.size() / 2), ref.end());
    limit = body_factor * ref[ref.size() / 2];
    return true;
  };
  // The limb ends before the first ring past the middle that is empty or larger than `limit`.
  // Vertices leave the queue by distance, so a ring is complete once a farther one is reached;
  // the search stops when the ring that ends the limb is complete instead of running on into
  // the body (at most 2 limb lengths: 20 ms a limb at 70k vertices, 24 searches per shape).
  int end = ref_last;
  auto limb_ends_within = [&](int complete) {
    while (end + 1 < nb && end + 1 <= complete && area[end + 1] > 0 && area[end + 1] <= limit)
      ++end;
    return end + 1 <= complete;
  };
  while (!q.empty()) {
    const auto [d, v] = q.top();
    q.pop();
    if (d > dist[v]) continue;
    const int b = static_cast<int>(d / bin);
    if (b >= nb) break;
    if (b - 1 >= ref_last) {  // rings 0 … b − 1 are complete
      if (limit < 0 && !set_limit()) break;
      if (limb_ends_within(b - 1)) break;
    }
    area[b] += varea[v];
    centroid[b] += varea[v] * V.row(v).transpose();
    for (const int w : vadj[v]) {
      const double nd = d + (V.row(v) - V.row(w)).norm();
      if (nd < dist[w]) {
        if (dist[w] == std::numeric_limits<double>::infinity()) scratch.touched.push_back(w);
        dist[w] = nd, q.push({nd, w});
      }
    }
  }
  for (const int v : scratch.touched) dist[v] = std::numeric_limits<double>::infinity();
  if (limit < 0 && !set_limit()) return 0.0;
  limb_ends_within(nb - 1);
  double len = 0;
  Vec3 prev = V.row(tip).transpose();
  for (int b = 0; b <= end; ++b) {
    if (area[b] <= 0) continue;
    const Vec3 c = centroid[b] / area[b];
    len += (c - prev).norm();
    prev = c;
  }
  return len;
}

// The tip vertex of a chain ending at an end node: of the vertices of the end node and its
// neighbour nodes, the one farthest from `from` (a node inside the limb).
int tip_vertex(const MatX3d& V, const SkeletonGraph& g, const std::vector<int>& vertex_node,
               const std::vector<int>& chain, int from) {
  std::vector<char> near(g.num_nodes(), 0);
  for (std::size_t i = chain.size() >= 3 ? chain.size() - 3 : 0; i < chain.size(); ++i) near[chain[i]] = 1;
  int best = -1;
  double d = -1;
  const Vec3 o = g.positions.row(from).transpose();
  for (std::size_t v = 0; v < vertex_node.size(); ++v)
    if (near[vertex_node[v]] && (V.row(static_cast<long>(v)).transpose() - o).norm() > d)
      d = (V.row(static_cast<long>(v)).transpose() - o).norm(), best = static_cast<int>(v);
  return best;
}

// A candidate partner pair {i, k} (i <= k) of the vertex correspondence, with its two-way cost.
struct PairCandidate {
  double cost;
  int i, k;
};

bool key_less(const PairCandidate& a, const PairCandidate& b) {
  return a.cost != b.cost ? a.cost < b.cost : a.i != b.i ? a.i < b.i : a.k < b.k;
}

bool same_key(const PairCandidate& a, const PairCandidate& b) {
  return a.cost == b.cost && a.i == b.i && a.k == b.k;
}

// The greedy matching of the candidates: taken by increasing (cost, i, k), each accepted when
// both its vertices are free (sets `sym` both ways and `done`). Computed without sorting all of
// them: a candidate that is the best remaining one at both its vertices is in the greedy
// matching, and accepting such candidates until none is left gives exactly the greedy
// matching (Preis 1999; the order is total, so it is unique). A few candidates are sorted
// per vertex instead of all at once: the global sort took a third of the correspondence at
// 70k vertices (0.2 s; 1.5M candidates over the rounds).
void greedy_matching(const std::vector<PairCandidate>& cand, std::vector<char>& done,
                     std::vector<int>& sym, int threads) {
  const std::size_t nv = done.size();
  auto ix = [](int v) { return static_cast<std::size_t>(v); };
#ifndef NDEBUG
  // Builds with assertions (the tests') check it against the plain greedy scan of the sorted
  // candidates, on every shape they symmetrize.
  std::vector<char> scan_done = done;
  std::vector<int> scan_sym = sym;
  {
    std::vector<PairCandidate> sorted = cand;
    std::sort(sorted.begin(), sorted.end(), key_less);
    for (const PairCandidate& c : sorted) {
      if (scan_done[ix(c.i)] || scan_done[ix(c.k)]) continue;
      scan_sym[ix(c.i)] = c.k, scan_sym[ix(c.k)] = c.i;
      scan_done[ix(c.i)] = scan_done[ix(c.k)] = 1;
    }
  }
#endif
  std::vector<int> start(nv + 1, 0);  // vertex v's candidates: list[start[v] .. start[v + 1])
  for (const PairCandidate& c : cand) {
    ++start[ix(c.i) + 1];
    if (c.k != c.i) ++start[ix(c.k) + 1];
  }
  for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  // Copies of the candidates, not their indices: each vertex's few are sorted and scanned in
  // place, without a lookup per comparison (camel's first round: 4.7 -> 2.9 ms).
  std::vector<PairCandidate> list(ix(start[nv]));
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (const PairCandidate& c : cand) {
      list[ix(fill[ix(c.i)]++)] = c;
      if (c.k != c.i) list[ix(fill[ix(c.k)]++)] = c;
    }
  }
  detail::parallel_chunks(nv, 1024, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v)
      std::sort(list.begin() + start[v], list.begin() + start[v + 1], key_less);
  });
  auto other = [](const PairCandidate& c, int v) { return c.i == v ? c.k : c.i; };
  // v's best candidate whose other vertex is free (null: none). `at` only moves forward: a
  // matched vertex stays matched.
  std::vector<int> at(start.begin(), start.end() - 1);
  auto best = [&](int v) -> const PairCandidate* {
    for (int& a = at[ix(v)]; a < start[ix(v) + 1]; ++a) {
      const PairCandidate& c = list[ix(a)];
      if (!done[ix(other(c, v))]) return &c;
    }
    return nullptr;
  };
  std::vector<int> pending;
  for (std::size_t v = nv; v-- > 0;)
    if (start[v + 1] > start[v] && !done[v]) pending.push_back(static_cast<int>(v));
  while (!pending.empty()) {
    const int v = pending.back();
    pending.pop_back();
    if (done[ix(v)]) continue;
    const PairCandidate* e = best(v);
    if (!e) continue;
    const PairCandidate c = *e;
    const int u = other(c, v);
    if (u != v) {
      const PairCandidate* f = best(u);
      if (!f || !same_key(*f, c)) continue;  // u has a better one: looked at again when it goes
    }
    sym[ix(c.i)] = c.k, sym[ix(c.k)] = c.i;
    done[ix(c.i)] = done[ix(c.k)] = 1;
    // The neighbours' best candidates may have gone with these two: look at them again.
    for (const int x : {c.i, c.k})
      for (int a = start[ix(x)]; a < start[ix(x) + 1]; ++a) {
        const int y = other(list[ix(a)], x);
        if (!done[ix(y)]) pending.push_back(y);
      }
  }
  assert(done == scan_done && sym == scan_sym);
}

// The vertex correspondence M_S ↔ M_R as a map on the vertices: i ↦ k when k's mirror image
// lies at i (SIS §5.2: closest point, refined among the K nearest by normal and distance).
// Candidate pairs {i, k} are accepted greedily by their two-way cost, each vertex once, which
// makes the map an involution wherever both sides are sampled alike; a vertex left over
// takes its best one-way candidate.
//
// Two maps come out. The constructor runs `opt.pairing_rounds` rounds among the K nearest and
// gives the left-overs their best one-way candidate (`local()`): the averaging targets use
// it, since a vertex's nearest image is where its partner's surface is. `complete()` goes on
// with `opt.wide_pairing_rounds` rounds of 2K, 4K, … neighbours among the left-overs and then
// augmenting paths (`augment()`), so that where the two sides are sampled differently (CGAL
// man, KIDS) the reported map still pairs nearly every vertex (measured: docs/symmetrize.md).
// Nothing but the report needs that map, so it can be completed while the deformation runs.
class MirrorPairing {
 public:
  MirrorPairing(const MatX3d& VS, const MatX3d& NS, const MatX3d& VR, const MatX3d& NR,
                const std::vector<char>& has_mirror, double h, double max_offset,
                const SymmetrizeOptions& opt)
      : VS_(VS), NS_(NS), VR_(VR), NR_(NR), h_(h), max_offset_(max_offset), opt_(opt) {
    const int nv = static_cast<int>(VS.rows());
    sym_.resize(static_cast<std::size_t>(nv));
    for (int v = 0; v < nv; ++v) sym_[static_cast<std::size_t>(v)] = v;
    for (int v = 0; v < nv; ++v)
      if (has_mirror[static_cast<std::size_t>(v)]) mirrored_.push_back(v);
    best_.assign(static_cast<std::size_t>(nv), -1);
    done_.assign(static_cast<std::size_t>(nv), 0);
    open_ = mirrored_;
    // A local round that pairs nobody would repeat itself: go on to the wide ones.
    for (int round = 0; round < opt.pairing_rounds && run_round(round == 0, 0, opt.threads) > 0;)
      ++round;
    local_ = completed();
  }

  [[nodiscard]] const std::vector<int>& local() const { return local_; }

  // The reported map, after the wide rounds (once; on `threads` threads, same result for any).
  std::vector<int> complete(int threads) {
    if (opt_.plausible_map) reopen_implausible();
    for (int wide = 1; wide <= opt_.wide_pairing_rounds; ++wide) {
      const std::size_t before = open_.size();
      const bool saturated = run_round(false, wide, threads) < 0;
      // More neighbours would only add candidates beyond max_offset, which a wide round
      // refuses; and a wide round that paired nobody left vertices whose plausible partners
      // are taken (the subdivided armadillo: 9.5k left-overs, 88 paired with 2K, none with
      // 4K–16K).
      if (!saturated || open_.size() == before) break;
    }
    augment();
    if (!opt_.plausible_map)
      pair_surplus(static_cast<std::size_t>(opt_.max_involution_violation *
                                            static_cast<double>(sym_.size())),
                   threads);
    swap_pairs(opt_.pair_swap_rounds);
    release_far_pairs(std::min(opt_.far_pair_release, opt_.max_involution_violation));
    return completed();
  }

  // How many vertices' reported partner k is not a plausible mirror partner: k's image lies
  // farther than max_offset from the vertex (a vertex with no mirror is its own partner and
  // not counted).
  [[nodiscard]] int implausible(const std::vector<int>& m) const {
    int n = 0;
    for (const int i : mirrored_)
      n += (VS_.row(i) - VR_.row(m[static_cast<std::size_t>(i)])).norm() > max_offset_;
    return n;
  }

 private:
  // Both images within max_offset of the other vertex: i and k may be mirror partners.
  [[nodiscard]] bool plausible(int i, int k) const {
    return (VS_.row(i) - VR_.row(k)).norm() <= max_offset_ &&
           (VS_.row(k) - VR_.row(i)).norm() <= max_offset_;
  }

  double cost(int i, int k) const {  // k's image as the partner of i
    return (VS_.row(i) - VR_.row(k)).norm() / h_ +
           opt_.normal_weight * (1.0 - NS_.row(i).dot(NR_.row(k)));
  }

  // The local rounds after the first pair left-overs with the nearest left-over images,
  // however far: 6% of TOSCA david1's vertices; on victoria1 a block of a foot's vertices
  // paired with themselves, 20 edges from their image. The averaging targets skip such pairs
  // (max_offset); in the reported map they stand as mutual pairs unless `plausible_map`
  // leaves them over again here, before the wide rounds, which take only plausible partners.
  void reopen_implausible() {
    auto ix = [](int v) { return static_cast<std::size_t>(v); };
    const std::size_t before = open_.size();
    for (const int i : mirrored_) {
      const int k = sym_[ix(i)];
      if (!done_[ix(i)] || k < i) continue;  // each pair once, from its smaller vertex
      if (plausible(i, k)) continue;
      done_[ix(i)] = done_[ix(k)] = 0;
      sym_[ix(i)] = i, sym_[ix(k)] = k;
      open_.push_back(i);
      if (k != i) open_.push_back(k);
    }
    if (open_.size() != before) std::sort(open_.begin(), open_.end());
  }

  // The pairs so far, with each vertex left over taking its best one-way candidate.
  [[nodiscard]] std::vector<int> completed() const {
    std::vector<int> m = sym_;
    for (const int i : mirrored_)
      if (!done_[static_cast<std::size_t>(i)] && best_[static_cast<std::size_t>(i)] >= 0)
        m[static_cast<std::size_t>(i)] = best_[static_cast<std::size_t>(i)];
    return m;
  }

  // Augmenting paths for the vertices the rounds left over (Berge; the forest search of
  // Edmonds without blossoms, phases as Hopcroft–Karp). Where one side has more vertices than
  // the other over a few tens of edges, a left-over's image lands where every vertex is
  // taken, and the nearest free vertex lies 20–40 edges from it (horse.ply, the libigl
  // armadillo). An alternating path from one left-over to another moves each pair on it by
  // a vertex or two, so the map's error grows a little along the path and two more vertices
  // are in mutual pairs. Each phase grows, from all left-overs at once, trees of alternating
  // paths through plausible partners (among the 2K nearest images, within max_offset both
  // ways; a vertex paired with itself, on the mirror plane, is not moved); an edge between
  // two trees is an augmenting path. The shortest are applied first, trees disjoint; at most
  // `augmenting_path_pairs` pairs are moved per side of a path.
  void augment() {
    if (opt_.augmenting_path_pairs <= 0 || open_.size() < 2) return;
    const std::size_t nv = sym_.size();
    auto ix = [](int v) { return static_cast<std::size_t>(v); };
    const detail::PointTree tree(VR_, mirrored_);
    const std::size_t kn = static_cast<std::size_t>(opt_.neighbours) * 2;
    // Each vertex's plausible partners, cheapest first, found when first needed.
    std::vector<std::vector<int>> partners(nv);
    std::vector<char> known(nv, 0);
    std::vector<int> rows;
    std::vector<double> d2;
    std::vector<std::pair<double, int>> by_cost;
    auto plausible = [&](int u) -> const std::vector<int>& {
      if (!known[ix(u)]) {
        known[ix(u)] = 1;
        tree.knn_within(VS_.row(u).transpose(), kn, max_offset_ * max_offset_, rows, d2);
        by_cost.clear();
        for (std::size_t q = 0; q < rows.size(); ++q) {
          const int v = rows[q];
          if (v == u || (VS_.row(v) - VR_.row(u)).norm() > max_offset_) continue;
          by_cost.emplace_back(cost(u, v) + cost(v, u), v);
        }
        std::sort(by_cost.begin(), by_cost.end());
        for (const auto& [c, v] : by_cost) partners[ix(u)].push_back(v);
      }
      return partners[ix(u)];
    };
    const int max_level = opt_.augmenting_path_pairs;
    enum : char { kNone, kOuter, kInner };
    std::vector<char> label(nv);
    std::vector<int> root(nv), parent(nv), level(nv);
    std::vector<int> queue;
    struct Bridge {
      int length, u, v;
    };
    std::vector<Bridge> bridges;
    std::vector<char> used(nv);
    // x (outer) and the tree path above it pair afresh, x with `partner`.
    auto flip = [&](int x, int partner) {
      while (true) {
        const int old = parent[ix(x)] < 0 ? -1 : sym_[ix(x)];
        sym_[ix(x)] = partner, sym_[ix(partner)] = x;
        if (old < 0) return;
        partner = old, x = parent[ix(x)];
      }
    };
    while (open_.size() >= 2) {
      std::fill(label.begin(), label.end(), kNone);
      queue.clear();
      bridges.clear();
      for (const int r : open_) {
        label[ix(r)] = kOuter, root[ix(r)] = r, parent[ix(r)] = -1, level[ix(r)] = 0;
        queue.push_back(r);
      }
      for (std::size_t head = 0; head < queue.size(); ++head) {
        const int u = queue[head];
        for (const int v : plausible(u)) {
          if (label[ix(v)] == kOuter) {
            if (root[ix(v)] != root[ix(u)]) bridges.push_back({level[ix(u)] + level[ix(v)], u, v});
            continue;
          }
          if (label[ix(v)] != kNone || level[ix(u)] >= max_level) continue;
          const int w = sym_[ix(v)];
          if (w == v || label[ix(w)] != kNone) continue;
          label[ix(v)] = kInner, label[ix(w)] = kOuter;
          root[ix(w)] = root[ix(u)], parent[ix(w)] = u, level[ix(w)] = level[ix(u)] + 1;
          queue.push_back(w);
        }
      }
      std::sort(bridges.begin(), bridges.end(), [](const Bridge& a, const Bridge& b) {
        return a.length != b.length ? a.length < b.length : a.u != b.u ? a.u < b.u : a.v < b.v;
      });
      std::fill(used.begin(), used.end(), 0);
      long applied = 0;
      for (const Bridge& b : bridges) {
        const int ra = root[ix(b.u)], rb = root[ix(b.v)];
        if (used[ix(ra)] || used[ix(rb)]) continue;
        used[ix(ra)] = used[ix(rb)] = 1;
        const int inner_v = parent[ix(b.v)] < 0 ? -1 : sym_[ix(b.v)];
        flip(b.u, b.v);
        if (inner_v >= 0) flip(parent[ix(b.v)], inner_v);
        done_[ix(ra)] = done_[ix(rb)] = 1;
        ++applied;
      }
      if (applied == 0) break;
      std::vector<int> left;
      for (const int i : open_)
        if (!done_[ix(i)]) left.push_back(i);
      open_.swap(left);
    }
#ifndef NDEBUG
    for (const int v : mirrored_)
      if (done_[ix(v)]) assert(sym_[ix(sym_[ix(v)])] == v);
#endif
  }

  // Candidate pairs among the vertices left over so far, each among its K · 2^wide nearest
  // left-over images (`first`: the constructor's first round, which also records each
  // vertex's best one-way candidate; wide > 0: plausible partners only). `saturated`, if
  // given: whether some vertex had all its k neighbours within max_offset.
  //
  // A wide round after the first asks only for the vertices whose last query reached k
  // neighbours within max_offset. Any other vertex i still left over saw all the left-over
  // images within max_offset of it. Its plausible partners are among them (a partner's image
  // lies within max_offset of i), each was a candidate pair with i, and the matching took
  // every one (it leaves no candidate pair with both ends free). So i's query would find no
  // candidate, in this round or a later one (the left-overs only shrink), and no other
  // vertex's query can pair with i. Skipping it changes nothing.
  std::vector<PairCandidate> candidates(bool first, int wide, int threads,
                                        bool* saturated = nullptr) {
    if (wide > 0 && reaches_further_.empty()) reaches_further_.assign(sym_.size(), 1);
    const detail::PointTree tree(VR_, open_);
    const std::size_t k = static_cast<std::size_t>(opt_.neighbours) << std::min(wide, 20);
    const double max_offset = max_offset_;
    // The candidates of chunks of `open_`, in parallel; the matchings order them totally, so
    // the result does not depend on how they were gathered.
    constexpr std::size_t chunk = 512;
    const std::size_t chunks = (open_.size() + chunk - 1) / chunk;
    std::vector<std::vector<PairCandidate>> found(chunks);
    std::vector<char> chunk_saturated(chunks, 0);
    detail::parallel_chunks(open_.size(), chunk, threads, [&](std::size_t begin, std::size_t end) {
      std::vector<int> rows;
      std::vector<double> d2;
      std::vector<PairCandidate>& out = found[begin / chunk];
      for (std::size_t at = begin; at < end; ++at) {
        const int i = open_[at];
        if (wide > 0 && !reaches_further_[static_cast<std::size_t>(i)]) continue;
        // A wide round takes only neighbours within max_offset, and asks the tree for no
        // others: among sparse left-overs its 2K-32K nearest reach far beyond that.
        tree.knn_within(
            VS_.row(i).transpose(), k,
            wide > 0 ? max_offset * max_offset : std::numeric_limits<double>::infinity(), rows, d2);
        const bool full = rows.size() == k && d2.back() <= max_offset * max_offset;
        chunk_saturated[begin / chunk] |= full;
        if (wide > 0) reaches_further_[static_cast<std::size_t>(i)] = full;
        double b = std::numeric_limits<double>::infinity();
        for (std::size_t q = 0; q < rows.size(); ++q) {
          const int k = rows[q];
          const double c = cost(i, k);
          if (first && c < b) b = c, best_[static_cast<std::size_t>(i)] = k;
          // A wide round pairs only plausible partners (as the targets' max_offset), both
          // ways: farther ones are not a mirror image, and the vertex keeps its nearest image
          // instead.
          if (wide > 0 && !plausible(i, k)) continue;
          out.push_back({c + cost(k, i), std::min(i, k), std::max(i, k)});
        }
      }
    });
    if (saturated)
      *saturated =
          std::find(chunk_saturated.begin(), chunk_saturated.end(), 1) != chunk_saturated.end();
    std::vector<PairCandidate> all;
    for (const auto& f : found) all.insert(all.end(), f.begin(), f.end());
    return all;
  }

  // Drops the vertices paired since from `open_`; returns how many.
  long close_paired() {
    std::vector<int> left;
    for (const int i : open_)
      if (!done_[static_cast<std::size_t>(i)]) left.push_back(i);
    const long paired = static_cast<long>(open_.size() - left.size());
    open_.swap(left);
    return paired;
  }

  // One round: the vertices left over so far are matched among themselves (`candidates`).
  // Returns how many it paired (a local round), or for a wide round that number, negated and
  // minus one when saturated.
  long run_round(bool first, int wide, int threads) {
    if (open_.size() < 2) return 0;
    bool saturated = false;
    std::vector<PairCandidate> cand = candidates(first, wide, threads, &saturated);
    greedy_matching(cand, done_, sym_, threads);
    if (first && opt_.pair_swap_rounds > 0) first_candidates_ = std::move(cand);
    const long paired = close_paired();
    return wide > 0 && saturated ? -paired - 1 : paired;
  }

  // The greedy matching takes the cheapest pairs first, and a vertex whose good partners are
  // gone by its turn takes a worse one: its partner lay 2-3 edges from its image for a tenth
  // of TOSCA david1's vertices, against under one edge for the nearest vertex to the image.
  // So pairs are swapped where that lowers their two-way costs (detail/pair_swaps.h), k among
  // i's candidates of the first round, never making more pairs implausible than it unmakes.
  void swap_pairs(int rounds) {
    if (rounds <= 0 || first_candidates_.empty()) return;
    const detail::SwapCandidates cand = detail::swap_candidates(sym_.size(), first_candidates_);
    detail::swap_pairs(
        sym_, mirrored_, cand, [&](int v) { return done_[static_cast<std::size_t>(v)] != 0; },
        [&](int a, int b) { return cost(a, b) + cost(b, a); },
        [&](int i, int j, int k, int l) {
          auto implausible = [&](int a, int b) { return plausible(a, b) ? 0 : 1; };
          return implausible(i, k) + implausible(j, l) <= implausible(i, j) + implausible(k, l);
        },
        rounds);
  }

  // A vertex whose partner lies more than `far_pair_edges` mean edge lengths from its mirror
  // image is not paired with its mirror: the matching gave its partner away (TOSCA david1's
  // thighs: of the pairs within 0.05 one way but not in the map, 47 of 84 lay 7 or more edges
  // from their image). Such vertices, the farthest first, take their best one-way candidate
  // instead (as a left-over does), while at most `budget` of the vertices are then not in
  // mutual pairs; a vertex whose best one-way candidate is its partner is left as it is.
  void release_far_pairs(double budget) {
    if (!(budget > 0) || !(opt_.far_pair_edges >= 0)) return;
    auto ix = [](int v) { return static_cast<std::size_t>(v); };
    const std::size_t nv = sym_.size();
    std::vector<int> m = completed();
    // Who maps to whom, to update the count of vertices not in mutual pairs as m changes.
    std::vector<std::vector<int>> into(nv);
    for (std::size_t v = 0; v < nv; ++v) into[ix(m[v])].push_back(static_cast<int>(v));
    auto lone = [&](int x) { return m[ix(m[ix(x)])] != x ? 1L : 0L; };
    long count = 0;
    for (std::size_t v = 0; v < nv; ++v) count += lone(static_cast<int>(v));
    const long allowed = static_cast<long>(budget * static_cast<double>(nv));
    std::vector<std::pair<double, int>> far;
    for (const int i : mirrored_) {
      const int j = sym_[ix(i)];
      if (!done_[ix(i)] || j == i || best_[ix(i)] < 0 || best_[ix(i)] == j) continue;
      const double d = (VS_.row(j) - VR_.row(i)).norm() / h_;
      if (d > opt_.far_pair_edges) far.emplace_back(-d, i);
    }
    std::sort(far.begin(), far.end());  // farthest first, then by id
    for (const auto& [minus_d, i] : far) {
      const int b = best_[ix(i)];
      // The vertices whose mutuality can change: i and those mapping to i.
      std::vector<int> touched = into[ix(i)];
      touched.push_back(i);
      long before = 0, after = 0;
      for (const int x : touched) before += lone(x);
      const int old = m[ix(i)];
      m[ix(i)] = b;
      for (const int x : touched) after += lone(x);
      if (count - before + after > allowed) {
        m[ix(i)] = old;
        break;
      }
      count += after - before;
      auto& from_old = into[ix(old)];
      from_old.erase(std::find(from_old.begin(), from_old.end(), i));
      into[ix(b)].push_back(i);
      done_[ix(i)] = 0;  // completed() gives it best_[i]
      sym_[ix(i)] = i;
    }
  }

  // Where one side has more vertices than the other (a longer or thicker limb), no involution
  // of plausible pairs exists: the surplus has no partner left. While more than `allowed`
  // vertices are left over, they are paired with each other, the cheapest pairs first,
  // however far; only as many as that takes, since each such pair is wrong both ways,
  // where the vertex's one-way nearest image was right (TOSCA-full cat1, 2.2% left over:
  // pairing them all took 1.9 points off its ground-truth score).
  void pair_surplus(std::size_t allowed, int threads) {
    auto ix = [](int v) { return static_cast<std::size_t>(v); };
    while (open_.size() > allowed && open_.size() >= 2) {
      std::vector<PairCandidate> cand = candidates(false, 0, threads);
      std::sort(cand.begin(), cand.end(), key_less);
      // The cheapest candidate of all finds both its vertices free: every pass pairs one.
      std::size_t open = open_.size();
      for (const PairCandidate& c : cand) {
        if (open <= allowed) break;
        if (done_[ix(c.i)] || done_[ix(c.k)]) continue;
        sym_[ix(c.i)] = c.k, sym_[ix(c.k)] = c.i;
        done_[ix(c.i)] = done_[ix(c.k)] = 1;
        open -= c.i == c.k ? 1 : 2;
      }
      close_paired();
    }
  }

  const MatX3d &VS_, &NS_, &VR_, &NR_;
  double h_, max_offset_;
  const SymmetrizeOptions& opt_;
  std::vector<int> sym_, best_, mirrored_, open_, local_;
  std::vector<char> done_;
  // Per vertex: its last wide round's query found k neighbours, all within max_offset (so a
  // wider one may find a plausible partner it has not seen).
  std::vector<char> reaches_further_;
  std::vector<PairCandidate> first_candidates_;  // the first round's, kept for swap_pairs
};

}  // namespace

MatX3d vertex_normals(const MatX3d& V, const MatX3i& F) {
  MatX3d N = MatX3d::Zero(V.rows(), 3);
  for (int f = 0; f < F.rows(); ++f) {
    const Vec3 a = V.row(F(f, 0)).transpose(), b = V.row(F(f, 1)).transpose(), c = V.row(F(f, 2)).transpose();
    const Vec3 n = (b - a).cross(c - a);  // length = twice the area: area weighting
    for (int k = 0; k < 3; ++k) N.row(F(f, k)) += n.transpose();
  }
  for (int v = 0; v < V.rows(); ++v) {
    const double l = N.row(v).norm();
    if (l > 0) N.row(v) /= l;
  }
  return N;
}

// `symmetrize`, with the input's bone weights given when the unused-segment test has computed
// them (detail/skinning_cache.h).
static SymmetrizeResult symmetrize_with(const SurfaceMesh& mesh, const SkeletonGraph& skeleton,
                                        const std::vector<int>& backbone, const std::vector<EndNodePair>& pairs,
                                        const SymmetrizeOptions& opt, const BoneWeights* given_weights) {
  Stopwatch total, clock;
  detail::check_symmetrize_inputs(mesh, skeleton, "symmetrize");
  if (opt.neighbours < 1 || opt.thickness_bins < 1 || opt.bone_tolerance < 0 ||
      opt.pairing_rounds < 1 || opt.wide_pairing_rounds < 0 || opt.augmenting_path_pairs < 0 ||
      opt.chain_shift_steps < 0 || !(opt.chain_shift_max >= 0 && opt.chain_shift_max < 0.5) ||
      opt.chain_end_rounds < 0 || !(opt.chain_end_ratio >= 0 && opt.chain_end_ratio < 1) ||
      !(opt.chain_end_min_gain >= 0 && opt.chain_end_min_gain < 1) ||
      !(opt.chain_end_fit_ratio > opt.chain_end_ratio && opt.chain_end_fit_ratio <= 1) ||
      !(opt.chain_end_start_shift >= 0 && std::isfinite(opt.chain_end_start_shift)) ||
      !(opt.central_branch_ratio >= 0 && std::isfinite(opt.central_branch_ratio)) ||
      !(opt.max_involution_violation >= 0 && opt.max_involution_violation <= 1) ||
      opt.centre_plane_spin_steps < 0 ||
      !(opt.centre_plane_spin_deg > 0 && opt.centre_plane_spin_deg < 90) ||
      opt.body_plane_limb_root_bands < 0 || opt.pair_swap_rounds < 0 ||
      !(opt.far_pair_release >= 0 && opt.far_pair_release <= 1) ||
      !(opt.far_pair_edges >= 0 && std::isfinite(opt.far_pair_edges)))
    throw InvalidInput(
        "symmetrize: neighbours, thickness_bins and pairing_rounds must be >= 1, bone_tolerance, "
        "wide_pairing_rounds, augmenting_path_pairs, chain_shift_steps and chain_end_rounds >= 0, "
        "chain_shift_max in [0, 0.5), chain_end_ratio and chain_end_min_gain in [0, 1), "
        "chain_end_fit_ratio in (chain_end_ratio, 1], chain_end_start_shift finite and >= 0, "
        "central_branch_ratio finite and >= 0, max_involution_violation in [0, 1], "
        "centre_plane_spin_steps >= 0, centre_plane_spin_deg in (0, 90), "
        "body_plane_limb_root_bands and pair_swap_rounds >= 0, far_pair_release in [0, 1], "
        "far_pair_edges finite and >= 0");
  if (opt.remove_unused) {
    // Remove first, then average the trimmed shape (ids from here on are the trimmed ones).
    Stopwatch unused_clock;
    UnusedSegmentOptions uo = opt.unused;
    uo.threads = opt.threads;
    uo.correspondence = opt.correspondence;
    detail::SkinningCache cache{opt.skinning, opt.bone_tolerance, std::nullopt};
    UnusedSegmentResult u = detail::remove_unused_segments(mesh, skeleton, backbone, pairs, uo, cache);
    SymmetrizeOptions inner = opt;
    inner.remove_unused = false;
    SymmetrizeResult r =
        u.removed.empty()
            ? symmetrize_with(mesh, skeleton, backbone, pairs, inner, cache.weights ? &*cache.weights : nullptr)
            : symmetrize_with(u.mesh, u.skeleton, u.backbone, u.pairs, inner, nullptr);
    r.warnings.insert(r.warnings.begin(), u.warnings.begin(), u.warnings.end());
    r.unused = std::move(u);
    r.seconds.total = unused_clock.seconds();
    r.seconds.unused = r.unused.seconds;
    return r;
  }
  SymmetrizeResult r;
  const MatX3d& V0 = mesh.V;
  const MatX3i& F = mesh.F;
  const int nv = mesh.num_vertices();

  // 1. Skeleton correspondence and edits (SIS §5.1).
  report_progress(opt.progress, "correspondence", 0);
  r.correspondence = match_skeleton_sides(skeleton, backbone, pairs, opt.correspondence);
  const SkeletonCorrespondence& c = r.correspondence;
  r.warnings = c.warnings;
  r.skeleton = symmetrize_skeleton(with_radius(skeleton, V0), c, opt.edits);
  const KeyGraph kg = key_graph(skeleton);
  r.bones = skeleton_bones(skeleton, kg, skeleton.normalization.length_from_unit(opt.bone_tolerance));
  r.seconds.correspondence = clock.seconds();

  // 2. Skinning: M_S follows the stretched bones, scaled across to the average thickness.
  report_progress(opt.progress, "skinning", 0);
  clock.restart();
  SkinningOptions skinning = opt.skinning;
  skinning.threads = opt.threads;
  std::optional<BoneWeights> own_weights;
  if (!given_weights) own_weights = bone_weights(V0, F, skeleton, r.bones, skinning);
  const BoneWeights& w = given_weights ? *given_weights : *own_weights;
  // The report's per-pair SDF of the input's tip regions depends on nothing computed below: with
  // more than one thread it runs on one of its own while the shape is skinned, reflected and
  // deformed (the deformation's factorization leaves the other cores idle). Each face's value
  // is computed alone, so the values do not depend on this.
  std::vector<std::vector<int>> branches_before;
  for (std::size_t k = 0; k < c.pairs.size(); ++k)
    for (int side = 0; side < 2; ++side)
      branches_before.push_back(
          shortest_path(skeleton, c.joins[k][side], side == 0 ? c.pairs[k].a_node : c.pairs[k].b_node));
  const auto tips = tip_region_faces(mesh, skeleton, w.vertex_node, branches_before, 60);
  const bool side_threads = detail::resolve_threads(opt.threads) > 1;
  std::future<RegionSdf> sdf_before;
  if (side_threads)
    sdf_before = std::async(std::launch::async, [&mesh, &tips] { return region_sdf(mesh, tips, 1); });
  r.bone_thickness_scale = opt.equalize_thickness
                               ? thickness_scales(V0, skeleton, c, r.bones, w, opt.thickness_bins, opt.thickness_tolerance)
                               : std::vector<double>(r.bones.bones.size(), 1.0);
  const SkeletonGraph sk = with_radius(skeleton, V0);
  // M_S for given per-chain stretch factors.
  auto skin = [&](const std::vector<std::array<double, 2>>& k) {
    r.skeleton = symmetrize_skeleton(sk, c, opt.edits, &k);
    const SkeletonGraph& S = r.skeleton.skeleton;
    std::vector<BoneTransform> T(r.bones.bones.size());
    for (std::size_t j = 0; j < T.size(); ++j) {
      const Bone& b = r.bones.bones[j];
      T[j] = stretch_bone(skeleton.positions.row(b.from).transpose(), skeleton.positions.row(b.to).transpose(),
                          S.positions.row(b.from).transpose(), S.positions.row(b.to).transpose(),
                          r.bone_thickness_scale[j]);
    }
    return blend(V0, w, T);
  };
  std::vector<std::array<double, 2>> stretch(c.chains.size());
  for (std::size_t k = 0; k < c.chains.size(); ++k) stretch[k] = {r.skeleton.stretch_a[k], r.skeleton.stretch_b[k]};
  MatX3d VS = skin(stretch);

  // Limb lengths as a user sees them: the skeleton's joining nodes sit wherever the contraction
  // left them inside the body, so equal skeleton lengths leave the visible limbs unequal
  // (measured: docs/symmetrize.md). Chains leaving the backbone are therefore corrected by the
  // limb length measured on M_S, a few fixed-point rounds.
  const auto vadj = vertex_adjacency(nv, F);
  const KeyGraph& key = kg;
  struct LimbSide {
    int tip = -1;
    double expected = 0;
  };
  std::vector<std::array<LimbSide, 2>> limbs(c.chains.size());
  std::vector<std::array<double, 2>> limb_before(c.chains.size(), {0.0, 0.0});
  // The vertex areas of the shape measured (computed once per shape, not per limb).
  LimbSearchScratch scratch;
  auto measure = [&](const MatX3d& V, const Eigen::VectorXd& areas, std::size_t k, int side) {
    const LimbSide& l = limbs[k][side];
    return surface_limb_length(V, vadj, areas, l.tip, l.expected, opt.edits.body_radius_factor, opt.length_bins,
                               scratch);
  };
  const Eigen::VectorXd areas0 = vertex_areas(V0, F);
  bool left_alone = false;  // a pair's skeleton stretch withdrawn: M_S is skinned again
  for (std::size_t k = 0; k < c.chains.size(); ++k) {
    const MatchedChain& ch = c.chains[k];
    if (ch.parent >= 0 || key.degree[ch.a.back()] != 1 || key.degree[ch.b.back()] != 1) continue;
    const auto [sa, sb] = r.skeleton.stretch_start[k];
    limbs[k][0] = {tip_vertex(V0, skeleton, w.vertex_node, ch.a, ch.a[sa]),
                   path_length(skeleton, std::vector<int>(ch.a.begin() + sa, ch.a.end()))};
    limbs[k][1] = {tip_vertex(V0, skeleton, w.vertex_node, ch.b, ch.b[sb]),
                   path_length(skeleton, std::vector<int>(ch.b.begin() + sb, ch.b.end()))};
    for (int side = 0; side < 2; ++side) limb_before[k][side] = measure(V0, areas0, k, side);
    // The ring-area jump can fire far from the body (a knee, an ankle, a skirt's hem): on TOSCA
    // legs it gave 0.04 against 0.19 of the diagonal for two equal legs, and the correction then
    // stretched one leg by 42%. A measure that disagrees with the skeleton's length from where
    // the limb leaves the body by more than `limb_measure_tolerance`, or a ratio of the two
    // sides' measures further than `limb_ratio_tolerance` from the skeleton's ratio, is not
    // used. Then the skeleton and the surface disagree, and neither can be trusted: that pair
    // keeps its lengths (unless `skeleton_length_fallback`). On TOSCA, whose limbs are equal,
    // the skeleton lengths of 9 of the 13 shapes' pairs differ by 8–20% (the joins sit where the
    // pose left them), and stretching them made michael0's hands, horse5's and centaur0's legs
    // 5–10% unequal (docs/symmetrize.md).
    const double ea = limbs[k][0].expected, eb = limbs[k][1].expected;
    const double ga = limb_before[k][0], gb = limb_before[k][1];
    // The two measures must also agree on which side is the longer one where the surface
    // sees a difference to correct: TOSCA michael0's equal arms measured 71.3 and 66.1 on the
    // surface and 72.0 and 74.7 on the skeleton, horse0's legs 102 / 110 and 86 / 79.
    // And the skeleton has to see at least `length_confirm_fraction` of that difference:
    // TOSCA-full cat1's equal front legs measured 38.3 / 34.5 on the surface and 29.88 / 29.87
    // on the skeleton.
    const bool differ = std::abs(ga - gb) > opt.edits.length_tolerance * 0.5 * (ga + gb);
    const bool confirmed = (ga - gb) * (ea - eb) > 0 &&
                           std::abs(ea - eb) / (ea + eb) >=
                               opt.length_confirm_fraction * std::abs(ga - gb) / (ga + gb);
    const bool ratio_off =
        ea > 0 && eb > 0 && ga > 0 && gb > 0 &&
        (std::abs(std::log((ga / gb) / (ea / eb))) > std::log1p(opt.limb_ratio_tolerance) ||
         (differ && !confirmed));
    for (int side = 0; side < 2; ++side) {
      const double expected = limbs[k][side].expected, got = limb_before[k][side];
      if (ratio_off || (expected > 0 && got > 0 && std::abs(got / expected - 1.0) > opt.limb_measure_tolerance)) {
        r.warnings.push_back("pair " + std::to_string(ch.pair) +
                             (opt.skeleton_length_fallback
                                  ? ": the limb length measured on the surface disagrees with the "
                                    "skeleton; skeleton lengths used"
                                  : ": the limb length measured on the surface disagrees with the "
                                    "skeleton; lengths left as they were"));
        limb_before[k] = {0.0, 0.0};
        if (!opt.skeleton_length_fallback && (stretch[k][0] != 1.0 || stretch[k][1] != 1.0))
          stretch[k] = {1.0, 1.0}, left_alone = true;
        break;
      }
    }
  }
  if (left_alone) VS = skin(stretch);
  if (opt.edits.equalize_lengths)
    for (int round = 0; round < opt.length_rounds; ++round) {
      bool changed = false;
      const Eigen::VectorXd areas = vertex_areas(VS, F);
      for (std::size_t k = 0; k < c.chains.size(); ++k) {
        if (limb_before[k][0] <= 0 || limb_before[k][1] <= 0) continue;
        const double target = 0.5 * (limb_before[k][0] + limb_before[k][1]);
        if (std::abs(limb_before[k][0] - limb_before[k][1]) <= opt.edits.length_tolerance * target) {
          if (stretch[k][0] != 1.0 || stretch[k][1] != 1.0) stretch[k] = {1.0, 1.0}, changed = true;
          continue;  // equal within what can be measured: leave the limbs alone
        }
        for (int side = 0; side < 2; ++side) {
          const double now = measure(VS, areas, k, side);
          if (now <= 0) continue;
          // The stretch acts beyond the chain's start, the measure from the body's surface, so
          // the factor needed is a little more than target / before, but not more than
          // `length_correction_limit` × that change: a measure that stops answering to the
          // stretch (its ring-area jump moving with it) drove TOSCA michael0's arm to 1.77 ×.
          const double needed = target / limb_before[k][side] - 1.0;
          const double bound = 1.0 + opt.length_correction_limit * needed;
          stretch[k][side] = std::clamp(stretch[k][side] * target / now, std::min(1.0, bound),
                                        std::max(1.0, bound));
          changed = true;
        }
      }
      if (!changed) break;
      VS = skin(stretch);
    }
  // A correction that did not bring the two sides' measures much closer is undone: the measure
  // was not following the limb (TOSCA horse0's legs: 8% apart before, 7% after, both made 20%
  // longer, before the two measures had to agree on the longer side).
  if (opt.edits.equalize_lengths && opt.length_rounds > 0) {
    const Eigen::VectorXd areas = vertex_areas(VS, F);
    bool undone = false;
    for (std::size_t k = 0; k < c.chains.size(); ++k) {
      if (limb_before[k][0] <= 0 || limb_before[k][1] <= 0 ||
          (stretch[k][0] == 1.0 && stretch[k][1] == 1.0))
        continue;
      const double a = measure(VS, areas, k, 0), b = measure(VS, areas, k, 1);
      if (a > 0 && b > 0 &&
          std::abs(a - b) <=
              opt.length_kept_difference * std::abs(limb_before[k][0] - limb_before[k][1]))
        continue;
      r.warnings.push_back("pair " + std::to_string(c.chains[k].pair) +
                           ": the limb lengths measured on the surface did not come together; "
                           "lengths left as they were");
      stretch[k] = {1.0, 1.0};
      undone = true;
    }
    if (undone) VS = skin(stretch);
  }
  r.limb_lengths_before = limb_before;
  r.limb_lengths_after.assign(c.chains.size(), {0.0, 0.0});
  r.seconds.skinning = clock.seconds();

  // What the deformation needs of M_S alone (Δ, ΔΔ, the symbolic factorization) is prepared
  // on a thread of its own while the reflection runs (bit for bit the same result).
  std::future<LaplacianDeformer> deformer_ready;
  LaplacianOptions laplacian = opt.laplacian;
  laplacian.threads = opt.threads;
  if (!opt.skeleton_only && side_threads)
    deformer_ready = std::async(
        std::launch::async, [&VS, &F, &laplacian] { return LaplacianDeformer(VS, F, laplacian); });

  // 3. The reflected shape M_R and the vertex correspondence M_S ↔ M_R (SIS §5.2).
  report_progress(opt.progress, "reflection", 0);
  clock.restart();
  const SkeletonGraph& S1 = r.skeleton.skeleton;
  SkeletonMirror mirror(S1, c, r.bones);
  // The limb chains' twists, shifts and end motions and the torso's planes read and set
  // disjoint parts of the mirror (side frames, twists, shifts and end motions; centre normals
  // and offsets; the end planes reflect centre points only): with helper
  // threads they run side by side, which fills the gaps each leaves (a few bins, a few chains
  // of unequal size).
  auto chain_fits = [&] {
    mirror.refine_chains(VS, w.heaviest, opt.chain_twist_steps, opt.chain_twist_min_gain,
                         opt.chain_shift_steps, opt.chain_shift_max, opt.threads,
                         opt.chain_end_rounds > 0 ? opt.chain_end_ratio : 1.0);
    // The outer ends (hands, feet) after their chains' twists and shifts, which they start from.
    mirror.refine_chain_ends(VS, w.heaviest, opt.chain_end_ratio, opt.chain_end_rounds,
                             opt.chain_end_min_gain, opt.threads, opt.chain_end_fit_ratio,
                             opt.chain_end_start_shift);
  };
  std::future<void> chains_done;
  if (side_threads) chains_done = std::async(std::launch::async, chain_fits);
  // The torso's planes, then the ends' (after the torso's, whose outermost bins they start from).
  auto fit_planes = [&] {
    if (opt.centre_plane_rounds > 0)
      mirror.refine_centre_planes(VS, w.heaviest, opt.centre_plane_bins, opt.centre_plane_rounds,
                                  opt.centre_plane_max_turn_deg, opt.centre_plane_root_fraction,
                                  opt.centre_plane_max_vertices, opt.threads, nullptr,
                                  opt.centre_plane_spin_steps, opt.centre_plane_spin_deg);
    if (opt.end_plane_steps > 1)
      mirror.refine_end_planes(VS, w.heaviest, opt.end_plane_steps, opt.end_plane_min_gain,
                               opt.end_plane_near_best, opt.centre_plane_max_vertices, opt.threads);
  };
  fit_planes();
  if (chains_done.valid())
    chains_done.get();
  else
    chain_fits();
  // Unused branches off the backbone get the plane where they join; those on the mirror plane
  // (a snout beside the backbone's end in the head) also fit the planes, which are fitted
  // again with them. Left without a mirror, tosca_full cat1's head scored 83.1% (94.8% so;
  // 84.4% without fitting the planes again); michael1's branch off the chest to one side,
  // mirrored only, 81.3 → 83.8% (80.1% when it fitted the planes too).
  const SkeletonMirror::AdoptedBranches adopted =
      mirror.adopt_unused_branches(VS, w.heaviest, opt.central_branch_ratio);
  r.central_branches = adopted.central;
  r.mirrored_branches = adopted.mirrored;
  if (r.central_branches > 0) fit_planes();
  const MatX3d NS = vertex_normals(VS, F);
  MatX3d VR(nv, 3), NR(nv, 3);
  std::vector<char> has_mirror(nv, 0);
  // Beyond the outermost limb joins (P running into a tail or a neck), and near a limb's
  // root (shoulders, hips), a vertex also gets the torso's plane, and keeps the image that
  // lands nearer the surface (docs/symmetrize.md).
  std::unique_ptr<detail::PointTree> surface_tree;
  if (opt.body_plane_beyond_joins || opt.body_plane_limb_root > 0)
    surface_tree = std::make_unique<detail::PointTree>(VS);
  auto gap = [&](const Vec3& p) {
    return (VS.row(surface_tree->nearest(p)).transpose() - p).norm();
  };
  // A limb root's two gaps, kept until its band's choice (below); the torso image is found
  // again there for the bands that take it.
  struct RootImage {
    int band = -1;  // chain × bands + band; -1: not a candidate
    double limb_gap = 0.0, torso_gap = 0.0;
  };
  const int root_bands = opt.body_plane_limb_root_bands;
  std::vector<RootImage> roots(root_bands > 0 ? static_cast<std::size_t>(nv) : 0);
  detail::parallel_chunks(static_cast<std::size_t>(nv), 1024, opt.threads, [&](std::size_t begin, std::size_t end) {
    for (int v = static_cast<int>(begin); v < static_cast<int>(end); ++v) {
      Vec3 image, body_image;
      Eigen::Matrix3d M, body_M;
      const Vec3 x = VS.row(v).transpose();
      const int bone = w.heaviest[v];
      int chain = -1;
      double ratio = 0.0;
      has_mirror[v] = mirror.reflect(x, bone, image, &M);
      if (has_mirror[v] && opt.body_plane_beyond_joins &&
          mirror.reflect_across_body(x, bone, body_image, &body_M)) {
        if (gap(body_image) < gap(image)) image = body_image, M = body_M;
      } else if (has_mirror[v] && mirror.reflect_limb_root(x, bone, opt.body_plane_limb_root,
                                                           body_image, &body_M, &chain, &ratio)) {
        // Only onto the torso or the partner limb: a hand resting on the shoulder is not
        // the shoulder's image.
        const int near = surface_tree->nearest(body_image);
        if (mirror.may_pair(bone, w.heaviest[static_cast<std::size_t>(near)])) {
          const double torso_gap = (VS.row(near).transpose() - body_image).norm();
          if (root_bands > 0) {
            const int band = std::min(
                root_bands - 1, static_cast<int>(root_bands * ratio / opt.body_plane_limb_root));
            roots[static_cast<std::size_t>(v)] = {chain * root_bands + band, gap(image), torso_gap};
          } else if (torso_gap < gap(image)) {
            image = body_image, M = body_M;
          }
        }
      }
      VR.row(v) = image.transpose();
      NR.row(v) = (M * NS.row(v).transpose()).transpose();
    }
  });
  // Per chain and band of chain ratio, one choice for all its root vertices: the image kind
  // (limb frames or torso plane) whose images land nearer the surface on average. Chosen per
  // vertex, neighbours took either, and on TOSCA victoria1's hips and david1's shoulders the
  // mixture was worse than either alone (docs/symmetrize.md).
  if (root_bands > 0) {
    std::vector<std::array<double, 2>> sum(c.chains.size() * static_cast<std::size_t>(root_bands),
                                           {0.0, 0.0});
    for (const RootImage& ri : roots)
      if (ri.band >= 0)
        sum[static_cast<std::size_t>(ri.band)][0] += ri.limb_gap,
            sum[static_cast<std::size_t>(ri.band)][1] += ri.torso_gap;
    for (int v = 0; v < nv; ++v) {
      const RootImage& ri = roots[static_cast<std::size_t>(v)];
      if (ri.band < 0 ||
          !(sum[static_cast<std::size_t>(ri.band)][1] < sum[static_cast<std::size_t>(ri.band)][0]))
        continue;
      Vec3 image;
      Eigen::Matrix3d M;
      mirror.reflect_limb_root(VS.row(v).transpose(), w.heaviest[v], opt.body_plane_limb_root,
                               image, &M);
      VR.row(v) = image.transpose();
      NR.row(v) = (M * NS.row(v).transpose()).transpose();
    }
  }
  const double max_offset = skeleton.normalization.length_from_unit(opt.max_offset);
  MirrorPairing pairing(VS, NS, VR, NR, has_mirror, mean_edge_length(VS, F), max_offset, opt);
  const std::vector<int>& local_map = pairing.local();
  // The reported map's wide rounds need nothing computed after this point, and the
  // deformation's factorization runs on one core: with helper threads they run beside the
  // deformation and the measures, on one thread (the same map for any count).
  std::future<std::vector<int>> reported_map;
  if (side_threads)
    reported_map = std::async(std::launch::async, [&pairing] { return pairing.complete(1); });
  MatX3d targets = VS;
  Eigen::VectorXd weight = Eigen::VectorXd::Zero(nv);
  std::vector<char> constrained(static_cast<std::size_t>(nv), 0);
  // Each vertex writes only its own target and weight.
  auto average = [&](int i) {
    const int j = local_map[i];
    if (!has_mirror[i] || !has_mirror[j]) return;
    if ((VS.row(i) - VR.row(j)).norm() > max_offset) return;  // an implausible correspondence
    targets.row(i) = 0.5 * (VS.row(i) + VR.row(j));
    const int bone = w.heaviest[i];
    if (opt.radial_average && bone >= 0) {
      const Bone& b = r.bones.bones[static_cast<std::size_t>(bone)];
      const Vec3 vi = VS.row(i).transpose();
      const BonePoint own = closest_on_bone(S1, b, vi);
      const double ri = own.distance;
      const double rj = closest_on_bone(S1, b, VR.row(j).transpose()).distance;
      if (opt.radial_only) {
        // The vertex keeps its direction from the bone and its place along it; only its
        // distance becomes the mean. Averaging positions as well moves each vertex by half of
        // its partner's angular mismatch about the bone (10–20° on posed limbs); the
        // Laplacian fit of such targets lies inside the tube by r·(1 − cos), and equal limbs
        // came out 1.4% thinner (docs/symmetrize.md).
        if (ri > 0 && rj > 0)
          targets.row(i) = (own.point + (vi - own.point) * (0.5 * (ri + rj) / ri)).transpose();
      } else {
        const Vec3 t = targets.row(i).transpose();
        const BonePoint at = closest_on_bone(S1, b, t);
        // Only off the bone's end caps' axis and where the mean stayed on the same side.
        if (at.distance > 1e-9 * (ri + rj) && ri > 0 && rj > 0)
          targets.row(i) = (at.point + (t - at.point) * (0.5 * (ri + rj) / at.distance)).transpose();
      }
    }
    weight[i] = w.rigidity[i] * w.rigidity[i];
    constrained[static_cast<std::size_t>(i)] = 1;
  };
  detail::parallel_chunks(static_cast<std::size_t>(nv), 1024, opt.threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) average(static_cast<int>(i));
  });
  r.constrained_vertices = static_cast<int>(std::count(constrained.begin(), constrained.end(), 1));
  r.seconds.reflection = clock.seconds();

  // 4. Laplacian deformation towards the average (Eq. 4).
  report_progress(opt.progress, "deformation", 0);
  clock.restart();
  r.mesh = mesh;
  if (!opt.skeleton_only) {
    LaplacianDeformer deformer =
        deformer_ready.valid() ? deformer_ready.get() : LaplacianDeformer(VS, F, laplacian);
    r.mesh.V = deformer.deform(targets, weight, &r.laplacian);
  } else {
    r.mesh.V = VS;
  }
  if (!r.mesh.V.allFinite()) throw SolverError("symmetrize: the deformation produced non-finite coordinates");
  r.untangled_faces = untangle(V0, r.mesh.V, F, vadj, opt.untangle_rounds, &VS, true);
  if (mesh.has_normals()) {
    r.mesh.N = vertex_normals(r.mesh.V, F);
    r.mesh.FN = F;
  }
  r.seconds.deformation = clock.seconds();
  const Eigen::VectorXd areas1 = vertex_areas(r.mesh.V, F);
  for (std::size_t k = 0; k < c.chains.size(); ++k)
    for (int side = 0; side < 2; ++side)
      if (limb_before[k][side] > 0) r.limb_lengths_after[k][side] = measure(r.mesh.V, areas1, k, side);

  // 5. Per-pair figures before and after.
  clock.restart();
  RegionSdf before = sdf_before.valid() ? sdf_before.get() : region_sdf(mesh, tips, opt.threads);
  // The output has the input's faces: the input's tree, refitted, serves it (the same hits as
  // a new tree; camel: 1 ms instead of 5).
  if (before.tree && !before.tree->refit(r.mesh.V, r.mesh.F)) before.tree.reset();
  const std::vector<double> sdf1 =
      region_sdf(r.mesh, tips, opt.threads, std::move(before.tree)).mean;
  const std::vector<double>& sdf0 = before.mean;
  r.symmetric_map = reported_map.valid() ? reported_map.get() : pairing.complete(opt.threads);
  int violations = 0;
  for (int i = 0; i < nv; ++i)
    if (r.symmetric_map[r.symmetric_map[i]] != i) ++violations;
  r.involution_violation = static_cast<double>(violations) / nv;
  if (opt.refine_map && nv > opt.refine_map_max_vertices) {
    r.warnings.push_back(
        "the mesh has " + std::to_string(nv) + " vertices, more than the map refinement's " +
        std::to_string(opt.refine_map_max_vertices) + "; the unrefined map is reported");
  } else if (opt.refine_map) {
    Stopwatch refine_clock;
    MapRefinementOptions mo = opt.map_refinement;
    mo.threads = opt.threads;
    MapRefinementResult refined = refine_symmetric_map(mesh, r.symmetric_map, mo);
    r.map_landmarks_sampled = refined.landmarks_sampled;
    r.map_landmarks_kept = refined.landmarks_kept;
    // On a dense or unevenly dense mesh more vertices are left without a mutual partner
    // (michael1 refined to 100k vertices: 4.5% → 7–9%). A refined map that is further from an
    // involution than max_involution_violation and than the map it started from is not used.
    if (refined.involution_violation >
        std::max(opt.max_involution_violation, r.involution_violation)) {
      r.warnings.push_back(
          "the geodesic map refinement left " +
          std::to_string(static_cast<int>(std::lround(100 * refined.involution_violation))) +
          "% of the vertices without a mutual partner; the unrefined map is reported");
    } else {
      r.symmetric_map = std::move(refined.map);
      r.map_refined_vertices = refined.changed;
      r.involution_violation = refined.involution_violation;
    }
    r.seconds.map_refinement = refine_clock.seconds();
  }
  r.implausible_partners = static_cast<double>(pairing.implausible(r.symmetric_map)) / nv;
  for (std::size_t k = 0; k < c.pairs.size(); ++k) {
    PairMeasure m;
    m.a_node = c.pairs[k].a_node, m.b_node = c.pairs[k].b_node;
    m.length_a_before = path_length(skeleton, branches_before[2 * k]);
    m.length_b_before = path_length(skeleton, branches_before[2 * k + 1]);
    m.length_a_after = path_length(S1, branches_before[2 * k]);
    m.length_b_after = path_length(S1, branches_before[2 * k + 1]);
    m.sdf_a_before = sdf0[2 * k], m.sdf_b_before = sdf0[2 * k + 1];
    m.sdf_a_after = sdf1[2 * k], m.sdf_b_after = sdf1[2 * k + 1];
    r.pairs.push_back(m);
  }
  r.seconds.measures = clock.seconds();
  r.seconds.total = total.seconds();
  report_progress(opt.progress, "deformation", 1);
  return r;
}

SymmetrizeResult symmetrize(const SurfaceMesh& mesh, const SkeletonGraph& skeleton, const std::vector<int>& backbone,
                            const std::vector<EndNodePair>& pairs, const SymmetrizeOptions& opt) {
  return symmetrize_with(mesh, skeleton, backbone, pairs, opt, nullptr);
}

void detail::check_symmetrize_inputs(const SurfaceMesh& mesh, const SkeletonGraph& skeleton, const std::string& who) {
  if (mesh.num_vertices() == 0 || mesh.num_faces() == 0) throw InvalidInput(who + ": the mesh is empty");
  if (!mesh.V.allFinite()) throw InvalidInput(who + ": the mesh has non-finite coordinates");
  if ((mesh.F.array() < 0).any() || (mesh.F.array() >= mesh.num_vertices()).any())
    throw InvalidInput(who + ": a face index is out of range");
  check_skeleton_graph(skeleton);
  if (skeleton.has_samples())
    for (const auto& s : skeleton.samples)
      for (const int v : s)
        if (v >= mesh.num_vertices())
          throw InvalidInput(who + ": the skeleton maps to vertex " + std::to_string(v) + ", but the mesh has " +
                             std::to_string(mesh.num_vertices()) + " (skeleton of another mesh?)");
}

}  // namespace skelsym
