// Symmetrization by copying limbs (docs/symmetrize.md, "Copy mode"). All CGAL of copy mode
// (hole filling, corefinement) lives in this TU.
#include "skelsym/symmetrize/copy_symmetrize.h"
#include "skelsym/symmetrize/unused_segments.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <queue>
#include <sstream>
#include <string>

// CGAL's headers between these two (hidden visibility), each block on its own so that
// formatting cannot reorder them.
#include "../detail/cgal_hidden_begin.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Polygon_mesh_processing/repair_self_intersections.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>

#include "../detail/cgal_hidden_end.h"

#include "skelsym/core/exceptions.h"
#include "detail/check_inputs.h"
#include "detail/skinning_cache.h"
#include "skelsym/core/stopwatch.h"
#include "skelsym/skeleton/key_graph.h"
#include "skelsym/skeleton/skeleton_paths.h"
#include "skelsym/skeleton/bones.h"
#include "skelsym/symmetrize/skeleton_mirror.h"
#include "skelsym/symmetrize/skinning.h"
#include "skelsym/symmetrize/symmetrize.h"
#include "../detail/point_tree.h"

namespace skelsym {
namespace {

// Epick: Simple_cartesian breaks hole filling (PITFALLS.md).
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using VIndex = Mesh::Vertex_index;
namespace PMP = CGAL::Polygon_mesh_processing;
using Tri = std::array<int, 3>;

Vec3 pos(const SkeletonGraph& g, int n) { return g.positions.row(n).transpose(); }

// The surface being edited, with where each vertex came from.
struct Work {
  MatX3d V;
  std::vector<Tri> F;
  std::vector<int> origin;   // input vertex at this exact position, or -1
  std::vector<int> copy_of;  // input vertex this is the mirror image of, or -1
};

// The input as a surface to edit: every vertex its own origin, no copies.
Work work_of(const SurfaceMesh& mesh) {
  Work w;
  w.V = mesh.V;
  for (int f = 0; f < mesh.num_faces(); ++f) w.F.push_back({mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2)});
  w.origin.resize(static_cast<std::size_t>(mesh.num_vertices()));
  std::iota(w.origin.begin(), w.origin.end(), 0);
  w.copy_of.assign(static_cast<std::size_t>(mesh.num_vertices()), -1);
  return w;
}

// Strict lexicographic order; exact positions identify vertices that CGAL kept (it never
// moves a vertex it does not create), whatever it renumbered. A sorted vector, not a hash,
// keeps the lookup deterministic.
bool position_less(const Vec3& a, const Vec3& b) {
  if (a.x() != b.x()) return a.x() < b.x();
  if (a.y() != b.y()) return a.y() < b.y();
  return a.z() < b.z();
}

struct Provenance {
  int origin = -1, copy_of = -1;
};

class PositionIndex {
 public:
  void add(const Vec3& p, Provenance id) { entries_.push_back({p, id}); }
  void finish() {
    std::stable_sort(entries_.begin(), entries_.end(),
                     [](const Entry& a, const Entry& b) { return position_less(a.p, b.p); });
  }
  [[nodiscard]] Provenance find(const Vec3& p) const {
    auto it = std::lower_bound(entries_.begin(), entries_.end(), p,
                               [](const Entry& e, const Vec3& q) { return position_less(e.p, q); });
    if (it == entries_.end() || position_less(p, it->p)) return {};
    return it->id;
  }

 private:
  struct Entry {
    Vec3 p;
    Provenance id;
  };
  std::vector<Entry> entries_;
};

// CGAL mesh of the given triangles over V (only the referenced vertices). Returns false when
// a face is refused (it would make the mesh non-manifold).
bool to_cgal(const MatX3d& V, const std::vector<Tri>& F, Mesh& m) {
  m.clear();
  std::vector<int> id(static_cast<std::size_t>(V.rows()), -1);
  std::vector<VIndex> vi;
  for (const Tri& t : F)
    for (const int v : t)
      if (id[v] < 0) {
        id[v] = static_cast<int>(vi.size());
        vi.push_back(m.add_vertex({V(v, 0), V(v, 1), V(v, 2)}));
      }
  for (const Tri& t : F)
    if (m.add_face(vi[id[t[0]]], vi[id[t[1]]], vi[id[t[2]]]) == Mesh::null_face()) return false;
  return true;
}

// Back from CGAL, compacted, provenance looked up by exact position.
Work from_cgal(Mesh& m, const PositionIndex& index) {
  m.collect_garbage();
  Work w;
  const int nv = static_cast<int>(m.number_of_vertices());
  w.V.resize(nv, 3);
  w.origin.assign(nv, -1);
  w.copy_of.assign(nv, -1);
  for (const VIndex v : m.vertices()) {
    const Point& p = m.point(v);
    const int i = static_cast<int>(v.idx());
    w.V.row(i) << p.x(), p.y(), p.z();
    const Provenance pr = index.find(w.V.row(i).transpose());
    w.origin[i] = pr.origin, w.copy_of[i] = pr.copy_of;
  }
  for (const auto f : m.faces()) {
    Tri t{};
    int k = 0;
    for (const VIndex v : CGAL::vertices_around_face(m.halfedge(f), m)) t[k++] = static_cast<int>(v.idx());
    w.F.push_back(t);
  }
  return w;
}

// Puts vertices and faces in an order that depends only on the geometry: CGAL's corefinement
// numbers the vertices it creates in an order that varies between runs (measured: two runs on
// homer gave the same surface with vertices in different places), so the output would not be
// byte-identical. Kept input vertices come first in input order, then the others by exact
// position; each face starts at its smallest vertex id (orientation kept) and faces are sorted.
void canonical_order(Work& w) {
  const int nv = static_cast<int>(w.V.rows());
  std::vector<int> order(static_cast<std::size_t>(nv));
  std::iota(order.begin(), order.end(), 0);
  auto row = [&](int v) { return Vec3(w.V.row(v).transpose()); };
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const bool ka = w.origin[a] >= 0, kb = w.origin[b] >= 0;
    if (ka != kb) return ka;
    if (ka && w.origin[a] != w.origin[b]) return w.origin[a] < w.origin[b];
    if (position_less(row(a), row(b))) return true;
    if (position_less(row(b), row(a))) return false;
    return w.copy_of[a] < w.copy_of[b];
  });
  std::vector<int> new_id(static_cast<std::size_t>(nv));
  Work out;
  out.V.resize(nv, 3);
  out.origin.resize(static_cast<std::size_t>(nv));
  out.copy_of.resize(static_cast<std::size_t>(nv));
  for (int k = 0; k < nv; ++k) {
    const int v = order[static_cast<std::size_t>(k)];
    new_id[static_cast<std::size_t>(v)] = k;
    out.V.row(k) = w.V.row(v);
    out.origin[static_cast<std::size_t>(k)] = w.origin[static_cast<std::size_t>(v)];
    out.copy_of[static_cast<std::size_t>(k)] = w.copy_of[static_cast<std::size_t>(v)];
  }
  for (const Tri& t : w.F) {
    Tri u{new_id[static_cast<std::size_t>(t[0])], new_id[static_cast<std::size_t>(t[1])], new_id[static_cast<std::size_t>(t[2])]};
    while (u[0] > u[1] || u[0] > u[2]) u = {u[1], u[2], u[0]};  // rotation keeps orientation
    out.F.push_back(u);
  }
  std::sort(out.F.begin(), out.F.end());
  w = std::move(out);
}

double face_area(const MatX3d& V, const Tri& t) {
  const Vec3 a = V.row(t[0]).transpose(), b = V.row(t[1]).transpose(), c = V.row(t[2]).transpose();
  return 0.5 * (b - a).cross(c - a).norm();
}

// Edge-connected components of a face subset (label per face, -1 outside the subset), and
// their sizes.
std::vector<int> face_components(const std::vector<Tri>& F, const std::vector<char>& in, int nv, std::vector<int>& size) {
  // Undirected edge -> faces, by sorting (deterministic).
  struct E {
    int a, b, f;
  };
  std::vector<E> edges;
  for (int f = 0; f < static_cast<int>(F.size()); ++f)
    if (in[f])
      for (int k = 0; k < 3; ++k) {
        const int a = F[f][k], b = F[f][(k + 1) % 3];
        edges.push_back({std::min(a, b), std::max(a, b), f});
      }
  std::sort(edges.begin(), edges.end(), [](const E& x, const E& y) {
    return x.a != y.a ? x.a < y.a : x.b != y.b ? x.b < y.b : x.f < y.f;
  });
  std::vector<int> parent(F.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (std::size_t i = 1; i < edges.size(); ++i)
    if (edges[i].a == edges[i - 1].a && edges[i].b == edges[i - 1].b) {
      const int x = find(edges[i].f), y = find(edges[i - 1].f);
      if (x != y) parent[std::max(x, y)] = std::min(x, y);
    }
  (void)nv;
  std::vector<int> label(F.size(), -1), root_label(F.size(), -1);
  size.clear();
  for (int f = 0; f < static_cast<int>(F.size()); ++f) {
    if (!in[f]) continue;
    const int r = find(f);
    if (root_label[r] < 0) root_label[r] = static_cast<int>(size.size()), size.push_back(0);
    label[f] = root_label[r];
    ++size[label[f]];
  }
  return label;
}

// Keeps only the largest component of the subset `in` (ties: the first).
void keep_largest(const std::vector<Tri>& F, std::vector<char>& in, int nv) {
  std::vector<int> size;
  const std::vector<int> label = face_components(F, in, nv, size);
  if (size.size() <= 1) return;
  const int best = static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
  for (std::size_t f = 0; f < F.size(); ++f)
    if (in[f] && label[f] != best) in[f] = 0;
}

// A limb's face region made a clean disc-like patch: one edge-connected piece whose
// complement is one piece too, and no vertex where the boundary touches itself (a vertex
// with two boundary fans cannot be capped or handed to CGAL). Returns false when that could
// not be reached.
bool clean_region(const std::vector<Tri>& F, int nv, std::vector<char>& region) {
  for (int round = 0; round < 10; ++round) {
    keep_largest(F, region, nv);
    std::vector<char> rest(F.size());
    for (std::size_t f = 0; f < F.size(); ++f) rest[f] = !region[f];
    keep_largest(F, rest, nv);
    for (std::size_t f = 0; f < F.size(); ++f) region[f] = !rest[f];
    // Boundary edges per vertex: directed edges of region faces whose twin is not in the region.
    std::vector<int> boundary_count(static_cast<std::size_t>(nv), 0);
    struct E {
      int a, b;
      char in;
    };
    std::vector<E> directed;
    for (std::size_t f = 0; f < F.size(); ++f)
      for (int k = 0; k < 3; ++k) directed.push_back({F[f][k], F[f][(k + 1) % 3], region[f]});
    std::sort(directed.begin(), directed.end(),
              [](const E& x, const E& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
    auto twin_in = [&](int a, int b) {
      auto it = std::lower_bound(directed.begin(), directed.end(), E{b, a, 0},
                                 [](const E& x, const E& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
      return it != directed.end() && it->a == b && it->b == a && it->in;
    };
    int total = 0;
    for (const E& e : directed)
      if (e.in && !twin_in(e.a, e.b)) ++boundary_count[e.a], ++total;
    if (total == 0) return false;  // the region is everything, or nothing
    std::vector<char> pinch(static_cast<std::size_t>(nv), 0);
    bool any = false;
    for (int v = 0; v < nv; ++v)
      if (boundary_count[v] > 1) pinch[v] = 1, any = true;
    if (!any) return true;
    for (std::size_t f = 0; f < F.size(); ++f)
      for (const int v : F[f])
        if (pinch[v]) region[f] = 1;
  }
  return false;
}

// Directed boundary loops of a face set (each loop in the faces' orientation).
std::vector<std::vector<int>> boundary_loops(const std::vector<Tri>& F) {
  std::vector<std::array<int, 2>> directed;
  for (const Tri& t : F)
    for (int k = 0; k < 3; ++k) directed.push_back({t[k], t[(k + 1) % 3]});
  std::sort(directed.begin(), directed.end());
  std::vector<std::array<int, 2>> border;
  for (const auto& e : directed)
    if (!std::binary_search(directed.begin(), directed.end(), std::array<int, 2>{e[1], e[0]})) border.push_back(e);
  // border is sorted by start vertex; clean regions have one outgoing border edge per vertex.
  std::vector<char> used(border.size(), 0);
  std::vector<std::vector<int>> loops;
  auto next_of = [&](int v) {
    auto it = std::lower_bound(border.begin(), border.end(), std::array<int, 2>{v, std::numeric_limits<int>::min()});
    while (it != border.end() && (*it)[0] == v && used[static_cast<std::size_t>(it - border.begin())]) ++it;
    return it != border.end() && (*it)[0] == v ? static_cast<long>(it - border.begin()) : -1L;
  };
  for (std::size_t i = 0; i < border.size(); ++i) {
    if (used[i]) continue;
    std::vector<int> loop;
    long e = static_cast<long>(i);
    while (e >= 0 && !used[static_cast<std::size_t>(e)]) {
      used[static_cast<std::size_t>(e)] = 1;
      loop.push_back(border[static_cast<std::size_t>(e)][0]);
      e = next_of(border[static_cast<std::size_t>(e)][1]);
    }
    loops.push_back(loop);
  }
  return loops;
}

// One limb on one side: the skeleton sub-tree beyond where it leaves the body.
struct Limb {
  int end = -1;   // an end node of the branch that defined it
  int join = -1;  // its joining node on the backbone
  int cut = -1;   // first node outside the body
  std::vector<int> path;    // join .. end
  std::vector<char> nodes;  // #N the sub-tree beyond (and including) `cut`
  Vec3 apex = Vec3::Zero(); // inside the body, behind the cut: the cap cone's apex
  double radius = 0;        // the limb's own radius (median over the outer half)
  double length = 0;        // skeleton length cut → end
  int end_nodes = 0;        // end nodes in the sub-tree
  bool ok = false;
  std::string why;
};

// The limb of branch join → end, with its common prefix with a partner branch (a stem both
// share) excluded from where it may be cut.
Limb make_limb(const SkeletonGraph& g, const std::vector<std::vector<int>>& adj, const KeyGraph& kg,
               const HangingSubtrees& hs, int join, int end, const std::vector<int>& partner_path,
               const CopyOptions& opt, bool along_backbone = false) {
  Limb L;
  L.end = end, L.join = join;
  L.path = shortest_path(g, join, end);
  if (L.path.size() < 2) {
    L.why = "branch to node " + std::to_string(end) + " has no edge";
    return L;
  }
  std::size_t first = 1;
  while (first < L.path.size() && first < partner_path.size() && L.path[first] == partner_path[first]) ++first;
  if (first >= L.path.size()) {
    L.why = "branch to node " + std::to_string(end) + " lies on its partner's stem";
    return L;
  }
  // Arc lengths from the join.
  std::vector<double> s(L.path.size(), 0.0);
  for (std::size_t i = 1; i < L.path.size(); ++i) s[i] = s[i - 1] + edge_length(g, L.path[i - 1], L.path[i]);
  std::vector<double> outer;
  for (std::size_t i = first; i < L.path.size(); ++i)
    if (s[i] >= 0.5 * (s[first] + s.back())) outer.push_back(g.radius[L.path[i]]);
  if (outer.empty()) outer.push_back(g.radius[L.path.back()]);
  std::nth_element(outer.begin(), outer.begin() + static_cast<long>(outer.size() / 2), outer.end());
  L.radius = outer[outer.size() / 2];
  // Walking in from the tip, the first node thicker than the body limit is in the body; the
  // limb starts just outside it.
  std::size_t cut = first;
  for (std::size_t i = L.path.size() - 1; i >= first && i > 0; --i)
    if (g.radius[L.path[i]] > opt.body_radius_factor * L.radius) {
      cut = std::min(i + 1, L.path.size() - 1);
      break;
    }
  L.cut = L.path[cut];
  L.length = s.back() - s[cut];
  // Apex: cap_depth_radii limb radii back from the cut along the branch (at most the join).
  const double depth = opt.cap_depth_radii * std::max(L.radius, g.radius[L.cut]);
  L.apex = pos(g, L.path[0]);
  for (std::size_t i = cut; i > 0; --i)
    if (s[cut] - s[i - 1] >= depth) {
      const double f = (s[cut] - depth - s[i - 1]) / std::max(1e-300, s[i] - s[i - 1]);
      L.apex = (1 - f) * pos(g, L.path[i - 1]) + f * pos(g, L.path[i]);
      break;
    }
  // The sub-tree beyond the cut (not back through the node before it).
  L.nodes.assign(static_cast<std::size_t>(g.num_nodes()), 0);
  std::vector<int> stack{L.cut};
  L.nodes[L.cut] = 1;
  const int before = L.path[cut - 1];
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    if (kg.degree[n] == 1) ++L.end_nodes;
    for (const int m : adj[n]) {
      if (m == before && n == L.cut) continue;
      if (L.nodes[m]) continue;
      if (hs.path_position[m] >= 0 && !along_backbone) {
        L.why = "the sub-tree beyond node " + std::to_string(L.cut) + " reaches the backbone (a skeleton loop)";
        return L;
      }
      L.nodes[m] = 1;
      stack.push_back(m);
    }
  }
  L.ok = true;
  return L;
}

// The faces of `w` that belong to a limb (at least two corners whose input vertex is assigned
// to one of its nodes), cleaned into one disc-like patch.
std::vector<char> limb_faces(const Work& w, const std::vector<int>& vertex_node, const Limb& L, bool& ok) {
  const int nv = static_cast<int>(w.V.rows());
  std::vector<char> vin(static_cast<std::size_t>(nv), 0);
  // Only input vertices at their input position can belong to a limb of the input skeleton.
  for (int v = 0; v < nv; ++v) vin[v] = w.origin[v] >= 0 && L.nodes[vertex_node[w.origin[v]]];
  std::vector<char> region(w.F.size(), 0);
  for (std::size_t f = 0; f < w.F.size(); ++f)
    region[f] = (vin[w.F[f][0]] + vin[w.F[f][1]] + vin[w.F[f][2]]) >= 2;
  ok = std::any_of(region.begin(), region.end(), [](char c) { return c != 0; }) && clean_region(w.F, nv, region);
  return region;
}

// Reflection across the plane through p with unit normal n, then a shift.
struct Reflection {
  Vec3 p = Vec3::Zero(), n = Vec3::UnitX(), shift = Vec3::Zero();
  [[nodiscard]] Vec3 apply(const Vec3& x) const { return x - 2.0 * (x - p).dot(n) * n + shift; }
};

// A copy's mirror plane shifted along its normal onto the torso's own plane. The plane goes
// through the source's joining node, and the skeletonizer pulls a junction towards the limbs
// that leave it: on generated humans the arms' join sat 0.015 off the body's plane, so the
// copy landed 0.03 too deep in the body and came out 6–11% shorter, measured from the body's
// surface. The shift is the one at which the reflected torso vertices lie nearest the
// surface (trimmed mean distance from the nearest vertex's tangent plane): a scan over
// ±`max_shift`, then a finer one. The plane is not turned: a torso as round as a generated
// figure's does not tell its own plane's direction (measured: docs/symmetrize.md).
Reflection shift_onto_torso(const MatX3d& V, const MatX3d& N, const detail::PointTree& tree,
                            const std::vector<int>& torso, const Reflection& R, double max_shift, double trim) {
  if (torso.size() < 3 || !(max_shift > 0)) return R;
  std::vector<int> rows;
  std::vector<double> d2, dist(torso.size());
  auto shifted = [&](double delta) {
    Reflection P = R;
    P.p = R.p + delta * R.n;
    return P;
  };
  auto cost = [&](double delta) {
    const Reflection P = shifted(delta);
    for (std::size_t i = 0; i < torso.size(); ++i) {
      const Vec3 q = P.apply(V.row(torso[i]).transpose());
      tree.knn(q, 1, rows, d2);
      dist[i] = std::abs((q - V.row(rows[0]).transpose()).dot(N.row(rows[0]).transpose()));
    }
    const auto keep = std::max<std::size_t>(1, static_cast<std::size_t>(trim * static_cast<double>(dist.size())));
    std::nth_element(dist.begin(), dist.begin() + static_cast<long>(keep - 1), dist.end());
    double sum = 0;
    for (std::size_t i = 0; i < keep; ++i) sum += dist[i];
    return sum / static_cast<double>(keep);
  };
  double best_delta = 0, best = cost(0.0);
  for (const double span : {max_shift, 0.1 * max_shift}) {  // steps of a tenth of the span
    const double from = best_delta;
    for (int k = -10; k <= 10; ++k) {
      const double d = from + span * k / 10.0;
      if (k == 0 || std::abs(d) > max_shift) continue;
      const double e = cost(d);
      if (e < best) best = e, best_delta = d;
    }
  }
  return shifted(best_delta);
}

// The mirrored copy of a region: its faces reflected (and reversed, since the reflection
// turns orientation), open where the limb was cut; the last row of PV is left for an apex.
void mirrored_piece(const Work& w, const std::vector<char>& region, const Reflection& R, MatX3d& PV,
                    std::vector<Tri>& PF, std::vector<int>& copy_of) {
  const int nv = static_cast<int>(w.V.rows());
  std::vector<int> id(static_cast<std::size_t>(nv), -1);
  std::vector<Tri> faces;
  int count = 0;
  for (std::size_t f = 0; f < w.F.size(); ++f)
    if (region[f]) {
      Tri t{};
      for (int k = 0; k < 3; ++k) {
        int& i = id[w.F[f][k]];
        if (i < 0) i = count++;
        t[k] = i;
      }
      faces.push_back(t);
    }
  PV.resize(count + 1, 3);
  copy_of.assign(static_cast<std::size_t>(count + 1), -1);
  for (int v = 0; v < nv; ++v)
    if (id[v] >= 0) {
      PV.row(id[v]) = R.apply(w.V.row(v).transpose()).transpose();
      copy_of[id[v]] = w.origin[v];
    }
  PV.row(count).setZero();
  PF.clear();
  for (const Tri& t : faces) PF.push_back({t[0], t[2], t[1]});
}

// The patch closed by a cone from its open end to `apex` (the last row of PV): each border
// edge (a → b) gets the face (b, a, apex), which keeps the orientation consistent.
std::vector<Tri> with_cone(const std::vector<Tri>& patch, int apex) {
  std::vector<Tri> all = patch;
  for (const auto& loop : boundary_loops(patch))
    for (std::size_t i = 0; i < loop.size(); ++i) all.push_back({loop[(i + 1) % loop.size()], loop[i], apex});
  return all;
}

// Caps every hole of `m` (triangulate, refine, fair: a smooth patch; a failed fairing keeps
// the refined flat patch, which is still closed).
int fill_holes(Mesh& m) {
  std::vector<Mesh::Halfedge_index> borders;
  PMP::extract_boundary_cycles(m, std::back_inserter(borders));
  for (const auto h : borders) {
    std::vector<Mesh::Face_index> nf;
    std::vector<VIndex> nvs;
    PMP::triangulate_refine_and_fair_hole(m, h, std::back_inserter(nf), std::back_inserter(nvs));
  }
  return static_cast<int>(borders.size());
}

// Whether a face from `first_cap` on (a cap: a fresh Surface_mesh appends the faces a hole
// filling adds) intersects another face other than along a shared edge or vertex. Only faces
// whose boxes overlap the caps' box are tested (the whole-mesh test took 1.2 s at 200k faces).
bool cap_intersects(const Mesh& m, std::size_t first_cap) {
  auto box_of = [&](Mesh::Face_index f) {
    CGAL::Bbox_3 b;
    for (const VIndex v : CGAL::vertices_around_face(m.halfedge(f), m)) b += m.point(v).bbox();
    return b;
  };
  CGAL::Bbox_3 caps;
  bool any = false;
  for (const auto f : m.faces())
    if (static_cast<std::size_t>(f.idx()) >= first_cap) caps += box_of(f), any = true;
  if (!any) return false;
  std::vector<Mesh::Face_index> near;
  for (const auto f : m.faces())
    if (static_cast<std::size_t>(f.idx()) >= first_cap || CGAL::do_overlap(box_of(f), caps)) near.push_back(f);
  std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
  PMP::self_intersections(near, m, std::back_inserter(pairs));
  for (const auto& [a, b] : pairs)
    if (static_cast<std::size_t>(a.idx()) >= first_cap || static_cast<std::size_t>(b.idx()) >= first_cap) return true;
  return false;
}

// The surface of `w` without the faces of `region`, each hole capped (nullptr: all of it, as
// it is). Returns why that failed, or "". The capped body must not intersect itself: the
// body as cut is tested once (not when `w` is known not to intersect itself, since fewer
// faces cannot intersect where all did not), then each cap against it.
std::string cut_and_cap(const Work& w, const std::vector<char>* region, Mesh& mb, bool w_clean) {
  std::vector<Tri> body;
  for (std::size_t f = 0; f < w.F.size(); ++f)
    if (region == nullptr || !(*region)[f]) body.push_back(w.F[f]);
  if (!to_cgal(w.V, body, mb)) return "the body cannot be loaded";
  if (region == nullptr) return "";
  if (!w_clean && PMP::does_self_intersect(mb)) return "the body without it intersects itself";
  fill_holes(mb);
  // A faired patch may bulge into a neighbouring limb (a leg's hole next to the other leg):
  // then a flat one.
  if (cap_intersects(mb, body.size())) {
    to_cgal(w.V, body, mb);
    std::vector<Mesh::Halfedge_index> borders;
    PMP::extract_boundary_cycles(mb, std::back_inserter(borders));
    for (const auto h : borders) {
      std::vector<Mesh::Face_index> nf;
      PMP::triangulate_hole(mb, h, std::back_inserter(nf));
    }
    if (cap_intersects(mb, body.size())) return "the capped body intersects itself";
  }
  return "";
}

int components(Mesh& m) {
  auto fcc = m.add_property_map<Mesh::Face_index, std::size_t>("f:cc_tmp").first;
  const std::size_t n = PMP::connected_components(m, fcc);
  m.remove_property_map(fcc);
  return static_cast<int>(n);
}

// The limb-side sign: +1 left, −1 right, from the area-weighted centroid of its region
// relative to the joining node.
double region_side(const Work& w, const std::vector<char>& region, const Vec3& p, const Vec3& n) {
  Vec3 c = Vec3::Zero();
  double a = 0;
  for (std::size_t f = 0; f < w.F.size(); ++f)
    if (region[f]) {
      const double fa = face_area(w.V, w.F[f]);
      for (const int v : w.F[f]) c += fa / 3.0 * w.V.row(v).transpose();
      a += fa;
    }
  return a > 0 ? (c / a - p).dot(n) : 0.0;
}

double region_area(const Work& w, const std::vector<char>& region) {
  double a = 0;
  for (std::size_t f = 0; f < w.F.size(); ++f)
    if (region[f]) a += face_area(w.V, w.F[f]);
  return a;
}

// n oriented towards + of the world axis it is most aligned with (the left/right convention).
Vec3 oriented(Vec3 n) {
  int axis = 0;
  n.cwiseAbs().maxCoeff(&axis);
  return n[axis] < 0 ? Vec3(-n) : n;
}

SkeletonGraph with_radius(const SkeletonGraph& g, const MatX3d& V, const std::vector<int>& vertex_node) {
  SkeletonGraph out = g;
  if (out.radius.size() == out.num_nodes() && out.radius.allFinite()) return out;
  out.radius = Eigen::VectorXd::Zero(out.num_nodes());
  Eigen::VectorXd count = Eigen::VectorXd::Zero(out.num_nodes());
  for (int v = 0; v < V.rows(); ++v) {
    const int n = vertex_node[v];
    out.radius[n] += (V.row(v) - out.positions.row(n)).norm();
    count[n] += 1;
  }
  for (int n = 0; n < out.num_nodes(); ++n)
    if (count[n] > 0) out.radius[n] /= count[n];
  return out;
}

// Mirror-plane normals along P. Per pair, its left-right direction (the vector between the
// two limbs' cut nodes) made perpendicular to the backbone tangent at its joins; a node of P
// takes the normal of the pair joining nearest to it along P. Unlike SkeletonMirror's frames
// transported along P, this does not turn with a backbone that bends into a limb (as when P
// runs through the lone arm of a figure whose other arm is missing, measured:
// docs/symmetrize.md).
struct PlaneNormals {
  std::vector<double> arc;                            // arc length along P per position
  std::vector<std::pair<double, Vec3>> pair_normals;  // (arc position, normal)
  std::vector<int> path_position;                     // #N position on P, -1 off P
  std::vector<Vec3> pair_points;                      // per pair normal: a point on its plane
  std::vector<std::array<Limb, 2>> pair_limbs;        // per correspondence pair, sides a and b
  // Signed distance of p from the plane of the pair nearest to `node` along P, through the
  // midpoint of that pair's cut nodes (where its limbs leave the body): a joining node can lie
  // off the plane where P bends into a limb.
  [[nodiscard]] double side(int node, const Vec3& p) const {
    const std::size_t k = nearest(node);
    return (p - pair_points[k]).dot(pair_normals[k].second);
  }
  [[nodiscard]] std::size_t nearest(int node) const {
    const double a = arc[static_cast<std::size_t>(path_position[node])];
    std::size_t best = 0;
    for (std::size_t k = 1; k < pair_normals.size(); ++k)
      if (std::abs(pair_normals[k].first - a) < std::abs(pair_normals[best].first - a)) best = k;
    return best;
  }
  [[nodiscard]] Vec3 at(int node) const { return pair_normals[nearest(node)].second; }
};

PlaneNormals plane_normals(const SkeletonGraph& g, const std::vector<std::vector<int>>& adj, const KeyGraph& kg,
                           const HangingSubtrees& hs, const SkeletonCorrespondence& c,
                           const std::vector<int>& backbone, const CopyOptions& opt, const std::string& who) {
  PlaneNormals out;
  out.path_position = hs.path_position;
  std::vector<double>& arc = out.arc;
  std::vector<std::pair<double, Vec3>>& pair_normals = out.pair_normals;
  arc.assign(backbone.size(), 0.0);
  for (std::size_t i = 1; i < backbone.size(); ++i) arc[i] = arc[i - 1] + edge_length(g, backbone[i - 1], backbone[i]);
  for (std::size_t k = 0; k < c.pairs.size(); ++k) {
    std::vector<int> A = shortest_path(g, c.joins[k][0], c.pairs[k].a_node);
    std::vector<int> B = shortest_path(g, c.joins[k][1], c.pairs[k].b_node);
    const bool shared = c.joins[k][0] == c.joins[k][1];
    out.pair_limbs.push_back({make_limb(g, adj, kg, hs, c.joins[k][0], c.pairs[k].a_node, shared ? B : std::vector<int>{}, opt),
                              make_limb(g, adj, kg, hs, c.joins[k][1], c.pairs[k].b_node, shared ? A : std::vector<int>{}, opt)});
    const Limb& la = out.pair_limbs.back()[0];
    const Limb& lb = out.pair_limbs.back()[1];
    std::size_t common = 0;
    while (common + 1 < A.size() && common + 1 < B.size() && A[common + 1] == B[common + 1]) ++common;
    const int ia = hs.path_position[c.joins[k][0]], ib = hs.path_position[c.joins[k][1]];
    // The body's axis where the two limbs part: P's direction over at least
    // `tangent_window_radii` × the joining node's radius on either side of the joins. Over
    // one edge it is the skeletonizer's noise at the junction: where P ends at the pelvis of a
    // figure whose P runs up the spine into the lone arm, it tilted the plane by 10–28°, and
    // the head was then taken for a lateral limb (measured: docs/symmetrize.md).
    const double window = opt.tangent_window_radii * g.radius[c.joins[k][0]];
    const double a_lo = arc[static_cast<std::size_t>(std::min(ia, ib))], a_hi = arc[static_cast<std::size_t>(std::max(ia, ib))];
    int lo = std::max(0, std::min(ia, ib) - 1), hi = std::min<int>(static_cast<int>(backbone.size()) - 1, std::max(ia, ib) + 1);
    while (lo > 0 && a_lo - arc[static_cast<std::size_t>(lo)] < window) --lo;
    while (hi + 1 < static_cast<int>(backbone.size()) && arc[static_cast<std::size_t>(hi)] - a_hi < window) ++hi;
    Vec3 t = pos(g, backbone[hi]) - pos(g, backbone[lo]);
    t = t.norm() > 0 ? Vec3(t.normalized()) : Vec3::Zero();
    A.erase(A.begin(), A.begin() + static_cast<long>(common));
    B.erase(B.begin(), B.begin() + static_cast<long>(common));
    // Where the two limbs leave the body (their cut nodes): set by the body, not by the
    // limbs' poses; the points at 20% of the branches (SkeletonMirror's) carry the pose and
    // tilted the plane by up to 22° on generated figures posed independently.
    const Vec3 v = la.cut >= 0 && lb.cut >= 0 ? Vec3(pos(g, la.cut) - pos(g, lb.cut))
                                              : Vec3(point_at_ratio(g, A, 0.2) - point_at_ratio(g, B, 0.2));
    const Vec3 vp = v - v.dot(t) * t;
    if (vp.norm() <= 1e-12) continue;
    pair_normals.push_back({0.5 * (arc[ia] + arc[ib]), oriented(vp.normalized())});
    out.pair_points.push_back(la.cut >= 0 && lb.cut >= 0 ? Vec3(0.5 * (pos(g, la.cut) + pos(g, lb.cut)))
                                                         : Vec3(0.5 * (point_at_ratio(g, A, 0.2) + point_at_ratio(g, B, 0.2))));
  }
  if (pair_normals.empty()) throw InvalidInput(who + ": no pair gives a left-right direction");
  return out;
}

// CGAL's experimental remove_self_intersections, after CGAL's remove_degenerate_faces: the
// repair's smoothing requires a mesh without degenerate faces. Only builds with CGAL's checks
// enforce that precondition (they threw on TOSCA wolf0's union, whose rounded seam has
// degenerate faces, where a Release build went on and succeeded), so without this step the
// two builds gave different outputs. True when m is then closed and free of
// self-intersections.
bool remove_intersections(Mesh& m) {
  try {
    if (!PMP::remove_degenerate_faces(m)) return false;
    PMP::experimental::remove_self_intersections(m);
  } catch (const std::exception&) {
    return false;  // an experimental function; the callers repair a copy, so nothing is lost
  }
  return CGAL::is_closed(m) && !PMP::does_self_intersect(m);
}

// The input with its self-intersections removed, and how its vertices relate to the input's.
struct RepairedInput {
  SurfaceMesh mesh;
  std::vector<int> from_input;  // #V_in: the repaired mesh's id of each input vertex, -1 when gone
  std::vector<int> to_input;    // #V_repaired: the input vertex at this exact position, or -1
  std::size_t intersecting_pairs = 0;
};

// CGAL's experimental remove_self_intersections on a closed input that intersects itself: the
// faces around each intersection are removed and the holes filled (and smoothed where that
// is enough). Nothing (std::nullopt) when the input is not a closed manifold, does not
// intersect itself, or still does after the repair. An input vertex the repair moved counts
// as gone: kept vertices keep their exact position.
std::optional<RepairedInput> without_self_intersections(const SurfaceMesh& mesh) {
  Mesh m;
  const int nv = mesh.num_vertices();
  for (int v = 0; v < nv; ++v) m.add_vertex({mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2)});
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (m.add_face(VIndex(static_cast<Mesh::size_type>(mesh.F(f, 0))),
                   VIndex(static_cast<Mesh::size_type>(mesh.F(f, 1))),
                   VIndex(static_cast<Mesh::size_type>(mesh.F(f, 2)))) == Mesh::null_face())
      return std::nullopt;
  if (!CGAL::is_closed(m)) return std::nullopt;
  RepairedInput out;
  {  // one pass finds them and counts them (the warning gives the count)
    std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
    PMP::self_intersections(m, std::back_inserter(pairs));
    if (pairs.empty()) return std::nullopt;
    out.intersecting_pairs = pairs.size();
  }
  if (!remove_intersections(m)) return std::nullopt;
  // Live vertices in index order: the input's first (their indices are the input ids), then
  // the ones the hole filling added.
  out.from_input.assign(static_cast<std::size_t>(nv), -1);
  std::vector<int> id(m.num_vertices(), -1);
  std::vector<Vec3> P;
  for (const VIndex v : m.vertices()) {
    const Point& p = m.point(v);
    const int i = static_cast<int>(v.idx());
    id[v.idx()] = static_cast<int>(P.size());
    const bool kept =
        i < nv && p.x() == mesh.V(i, 0) && p.y() == mesh.V(i, 1) && p.z() == mesh.V(i, 2);
    if (kept) out.from_input[static_cast<std::size_t>(i)] = id[v.idx()];
    out.to_input.push_back(kept ? i : -1);
    P.emplace_back(p.x(), p.y(), p.z());
  }
  out.mesh.V.resize(static_cast<long>(P.size()), 3);
  for (std::size_t i = 0; i < P.size(); ++i)
    out.mesh.V.row(static_cast<long>(i)) = P[i].transpose();
  out.mesh.F.resize(static_cast<long>(m.number_of_faces()), 3);
  long f = 0;
  for (const Mesh::Face_index face : m.faces()) {
    int k = 0;
    for (const VIndex v : CGAL::vertices_around_face(m.halfedge(face), m))
      out.mesh.F(f, k++) = id[v.idx()];
    ++f;
  }
  return out;
}

}  // namespace

CopySource parse_copy_source(const std::string& name) {
  if (name == "left") return CopySource::Left;
  if (name == "right") return CopySource::Right;
  if (name == "auto") return CopySource::Auto;
  throw InvalidInput("copy source must be left, right or auto, not '" + name + "'");
}

CopyResult copy_symmetrize(const SurfaceMesh& mesh, const SkeletonGraph& skeleton_in, const std::vector<int>& backbone,
                           const std::vector<EndNodePair>& pairs, const CopyOptions& opt) {
  Stopwatch total, clock;
  detail::check_symmetrize_inputs(mesh, skeleton_in, "copy_symmetrize");
  // A self-intersecting input is repaired first, and the copies are made on the repaired
  // surface by the same call; its maps are then composed with the repair's.
  double repair_seconds = 0;  // also spent when the repair did not succeed
  if (opt.repair_self_intersections) {
    std::optional<RepairedInput> repaired = without_self_intersections(mesh);
    repair_seconds = clock.seconds();
    if (repaired) {
      SkeletonGraph skeleton = skeleton_in;  // samples in the repaired mesh's ids
      if (skeleton.has_samples())
        for (auto& samples : skeleton.samples) {
          std::vector<int> kept;
          for (const int v : samples)
            if (const int k = repaired->from_input[static_cast<std::size_t>(v)]; k >= 0)
              kept.push_back(k);
          std::sort(kept.begin(), kept.end());
          samples = std::move(kept);
        }
      CopyOptions inner = opt;
      inner.repair_self_intersections = false;
      CopyResult r = copy_symmetrize(repaired->mesh, skeleton, backbone, pairs, inner);
      // Where no limb could be copied on it either, the input is left as it was (below): a
      // repair is not what the caller asked for.
      if (r.copied.empty()) {
        CopyOptions plain = opt;
        plain.repair_self_intersections = false;
        CopyResult unchanged = copy_symmetrize(mesh, skeleton_in, backbone, pairs, plain);
        unchanged.warnings.insert(
            unchanged.warnings.begin(),
            "copy: no limb could be copied on the input repaired where it intersects "
            "itself either; the input is left unrepaired");
        unchanged.seconds.repair = repair_seconds;
        unchanged.seconds.total = total.seconds();
        return unchanged;
      }
      const int gone = static_cast<int>(
          std::count(repaired->from_input.begin(), repaired->from_input.end(), -1));
      std::vector<int> old_to_new(static_cast<std::size_t>(mesh.num_vertices()), -1);
      for (std::size_t v = 0; v < old_to_new.size(); ++v)
        if (const int k = repaired->from_input[v]; k >= 0)
          old_to_new[v] = r.vertex_map_old_to_new[static_cast<std::size_t>(k)];
      r.vertex_map_old_to_new = std::move(old_to_new);
      auto to_input = [&](int k) {
        return k < 0 ? -1 : repaired->to_input[static_cast<std::size_t>(k)];
      };
      for (int& k : r.vertex_map_new_to_old) k = to_input(k);
      for (int& k : r.copy_of) k = to_input(k);
      r.warnings.insert(r.warnings.begin(), "copy: the input intersects itself (" +
                                                std::to_string(repaired->intersecting_pairs) +
                                                " face pairs); repaired there first, " +
                                                std::to_string(gone) +
                                                " input vertices removed or moved");
      r.seconds.repair = repair_seconds;
      r.seconds.total = total.seconds();
      return r;
    }
  }
  clock.restart();
  if (!(opt.body_radius_factor > 1.0) || !(opt.cap_depth_radii > 0) || !(opt.min_lateral_fraction >= 0) ||
      !(opt.free_tip_radii >= 0) || !(opt.auto_area_tolerance >= 0) || !(opt.torso_shift_radii >= 0) ||
      !(opt.torso_trim > 0 && opt.torso_trim <= 1))
    throw InvalidInput("copy_symmetrize: body_radius_factor must be > 1, cap_depth_radii > 0, torso_trim in (0, 1], "
                       "the other fractions >= 0");

  CopyResult r;
  r.seconds.repair = repair_seconds;
  report_progress(opt.progress, "copy", 0);
  r.correspondence = match_skeleton_sides(skeleton_in, backbone, pairs, opt.correspondence);
  const SkeletonCorrespondence& c = r.correspondence;
  r.warnings = c.warnings;
  const std::vector<int> vertex_node = vertex_nodes(skeleton_in, mesh.V);
  const SkeletonGraph g = with_radius(skeleton_in, mesh.V, vertex_node);
  const KeyGraph kg = key_graph(g);
  const auto adj = adjacency_lists(g);
  const HangingSubtrees hs = hanging_subtrees(g, backbone);
  const PlaneNormals planes = plane_normals(g, adj, kg, hs, c, backbone, opt, "copy_symmetrize");
  auto normal_at = [&](int node) { return planes.at(node); };
  r.seconds.correspondence = clock.seconds();

  // Limbs of the pairs; pairs whose branches end in the same limbs (fingers under one arm)
  // are copied once.
  clock.restart();
  struct Job {
    int pair = -1;
    Limb limb[2];  // side a, side b; for a synthesis only limb[0]
    bool synthesize = false;
  };
  std::vector<Job> jobs;
  std::vector<char> claimed(static_cast<std::size_t>(g.num_nodes()), 0);
  for (std::size_t k = 0; k < c.pairs.size(); ++k) {
    Job j;
    j.pair = static_cast<int>(k);
    j.limb[0] = planes.pair_limbs[k][0];
    j.limb[1] = planes.pair_limbs[k][1];
    if (!j.limb[0].ok || !j.limb[1].ok) {
      r.warnings.push_back("copy: pair " + std::to_string(k) + " skipped: " + (j.limb[0].ok ? j.limb[1].why : j.limb[0].why));
      continue;
    }
    bool overlap = false, same = false;
    for (int n = 0; n < g.num_nodes(); ++n) overlap |= j.limb[0].nodes[n] && j.limb[1].nodes[n];
    for (const Job& o : jobs)
      if (o.limb[0].cut == j.limb[0].cut && o.limb[1].cut == j.limb[1].cut) same = true;
    if (same) continue;  // another pair of the same two limbs
    for (const Job& o : jobs)
      for (int s = 0; s < 2; ++s)
        for (int t = 0; t < 2; ++t)
          for (int n = 0; n < g.num_nodes() && !overlap; ++n) overlap |= o.limb[s].nodes[n] && j.limb[t].nodes[n];
    if (overlap) {
      r.warnings.push_back("copy: pair " + std::to_string(k) + " skipped: its limbs overlap another pair's");
      continue;
    }
    for (int s = 0; s < 2; ++s)
      for (int n = 0; n < g.num_nodes(); ++n)
        if (j.limb[s].nodes[n]) claimed[n] = 1;
    jobs.push_back(std::move(j));
  }
  // Unpaired lateral branches off the backbone's interior: a missing partner (SIS Fig. 11).
  std::vector<char> paired(static_cast<std::size_t>(g.num_nodes()), 0);
  for (const EndNodePair& p : pairs) {
    if (p.a_node >= 0 && p.a_node < g.num_nodes()) paired[p.a_node] = 1;
    if (p.b_node >= 0 && p.b_node < g.num_nodes()) paired[p.b_node] = 1;
  }
  const detail::PointTree vertex_tree(mesh.V);
  // Candidates: end nodes off P joining its interior, and P's own end branches (from an end
  // of P to the first junction on it): the backbone search may run P through a limb whose
  // partner is missing, since an end of P matches itself with affinity 1 (A.2).
  struct Candidate {
    int end, join;
    bool along_backbone;
  };
  std::vector<Candidate> candidates;
  for (const int e : hs.end_nodes) {
    const int join = hs.joining_node[e];
    if (join < 0 || join == backbone.front() || join == backbone.back()) continue;  // a continuation of P
    candidates.push_back({e, join, false});
  }
  for (const bool front : {true, false}) {
    if (backbone.size() < 3) break;
    const int e = front ? backbone.front() : backbone.back();
    if (kg.degree[e] != 1) continue;
    for (std::size_t i = 1; i + 1 < backbone.size(); ++i) {
      const int n = backbone[front ? i : backbone.size() - 1 - i];
      if (kg.degree[n] >= 3) {
        candidates.push_back({e, n, true});
        break;
      }
    }
  }
  if (opt.synthesize_missing)
    for (const Candidate& cand : candidates) {
      const int e = cand.end, join = cand.join;
      if (paired[e] || claimed[e]) continue;
      Limb L = make_limb(g, adj, kg, hs, join, e, {}, opt, cand.along_backbone);
      if (!L.ok) {
        r.warnings.push_back("copy: unpaired branch to node " + std::to_string(e) + " not synthesized: " + L.why);
        continue;
      }
      bool overlap = false;
      for (int n = 0; n < g.num_nodes() && !overlap; ++n) overlap = L.nodes[n] && claimed[n];
      if (overlap) continue;  // part of a paired limb: copied or removed with it
      const Vec3 n = normal_at(join), pj = pos(g, join), tip = pos(g, e);
      const double lateral = std::abs((tip - pj).dot(n));
      const double branch_length = path_length(g, L.path);
      if (lateral < opt.min_lateral_fraction * branch_length) continue;  // a central part
      const Vec3 image = tip - 2.0 * (tip - pj).dot(n) * n;
      const int near = vertex_tree.nearest(image);
      if (near >= 0 && (mesh.V.row(near).transpose() - image).norm() < opt.free_tip_radii * L.radius) {
        r.warnings.push_back("copy: unpaired branch to node " + std::to_string(e) +
                             " not synthesized: its mirror image is occupied (an unmatched partner?)");
        continue;
      }
      Job j;
      j.synthesize = true;
      j.limb[0] = std::move(L);
      for (int m = 0; m < g.num_nodes(); ++m)
        if (j.limb[0].nodes[m]) claimed[m] = 1;
      jobs.push_back(std::move(j));
    }
  r.seconds.regions = clock.seconds();

  // The torso the planes are shifted onto (shift_onto_torso): the vertices of P's nodes
  // between the outermost joins of the jobs, outside every limb to be copied or synthesized.
  std::vector<int> torso;
  MatX3d surface_normals;
  if (opt.torso_shift_radii > 0 && !jobs.empty()) {
    int lo = static_cast<int>(backbone.size()), hi = -1;
    std::vector<char> in_limb(static_cast<std::size_t>(g.num_nodes()), 0);
    for (const Job& o : jobs)
      for (int s = 0; s < (o.synthesize ? 1 : 2); ++s) {
        const int at = hs.path_position[o.limb[s].join];
        if (at >= 0) lo = std::min(lo, at), hi = std::max(hi, at);
        for (int n = 0; n < g.num_nodes(); ++n) in_limb[n] |= o.limb[s].nodes[n];
      }
    std::vector<char> torso_node(static_cast<std::size_t>(g.num_nodes()), 0);
    for (int i = lo; i <= hi; ++i) {
      const int n = backbone[static_cast<std::size_t>(i)];
      torso_node[n] = !in_limb[n];
    }
    for (int v = 0; v < mesh.num_vertices(); ++v)
      if (vertex_node[v] >= 0 && torso_node[vertex_node[v]]) torso.push_back(v);
    if (!torso.empty()) surface_normals = vertex_normals(mesh.V, mesh.F);
  }
  auto torso_plane = [&](const Limb& S, const Reflection& R) {
    if (torso.empty()) return R;  // off, or no torso between the joins
    return shift_onto_torso(mesh.V, surface_normals, vertex_tree, torso, R, opt.torso_shift_radii * g.radius[S.join],
                            opt.torso_trim);
  };

  // Surgery, one limb at a time on the current surface.
  clock.restart();
  Work w = work_of(mesh);
  // Whether the surface is known not to intersect itself: the input is tested here, and every
  // union taken below is tested too, so it stays known.
  bool w_clean = false;
  {
    Mesh m0;
    if (!to_cgal(w.V, w.F, m0) || !CGAL::is_closed(m0)) {
      r.warnings.push_back("copy: the input is not a closed manifold; limbs are copied but the output may be open");
    } else {
      // The union with a mirrored limb needs a body that does not intersect itself; say so once
      // when the input does and was not repaired (the TOSCA 5k meshes have 6–395 intersecting
      // face pairs each, and every pair was skipped with a per-limb message that blamed the
      // cut).
      w_clean = !PMP::does_self_intersect(m0);
      if (!w_clean)
        r.warnings.push_back(
            std::string("copy: the input intersects itself") +
            (opt.repair_self_intersections ? " and CGAL's repair left intersections" : "") +
            "; a limb is copied only where the body without it does not (repair the mesh "
            "to copy the others)");
    }
  }
  for (std::size_t ji = 0; ji < jobs.size(); ++ji) {
    report_progress(opt.progress, "copy", static_cast<double>(ji) / static_cast<double>(jobs.size()));
    const Job& j = jobs[ji];
    CopiedBranch cb;
    cb.pair = j.pair;
    cb.synthesized = j.synthesize;
    std::vector<char> region[2];
    bool ok[2] = {false, j.synthesize};  // a synthesis has no target region to find
    region[0] = limb_faces(w, vertex_node, j.limb[0], ok[0]);
    if (!j.synthesize) region[1] = limb_faces(w, vertex_node, j.limb[1], ok[1]);
    std::string what = j.synthesize ? "synthesis of node " + std::to_string(j.limb[0].end)
                                    : "pair " + std::to_string(j.pair);
    if (!ok[0] || !ok[1]) {
      r.warnings.push_back("copy: " + what + " skipped: no clean surface patch for a limb");
      continue;
    }
    // Source and target.
    int src = 0;
    const Vec3 n0 = normal_at(j.limb[0].join);
    const double side0 = region_side(w, region[0], pos(g, j.limb[0].join), n0);
    bool left0 = side0 >= 0;
    if (!j.synthesize) {
      const double side1 = region_side(w, region[1], pos(g, j.limb[1].join), normal_at(j.limb[1].join));
      if ((side0 >= 0) == (side1 >= 0)) left0 = side0 >= side1;  // both on one side: the more +n is left
      const double a0 = region_area(w, region[0]), a1 = region_area(w, region[1]);
      switch (opt.from) {
        case CopySource::Left: src = left0 ? 0 : 1; break;
        case CopySource::Right: src = left0 ? 1 : 0; break;
        case CopySource::Auto:
          if (j.limb[0].end_nodes != j.limb[1].end_nodes) {
            src = j.limb[0].end_nodes > j.limb[1].end_nodes ? 0 : 1;
          } else if (std::abs(a0 - a1) > opt.auto_area_tolerance * 0.5 * (a0 + a1)) {
            src = a0 > a1 ? 0 : 1;
          } else {
            src = left0 ? 0 : 1;
          }
          break;
      }
      cb.target_end = j.limb[1 - src].end;
      cb.target_cut = j.limb[1 - src].cut;
      cb.target_area = src == 0 ? a1 : a0;
      cb.target_length = j.limb[1 - src].length;
      cb.source_area = src == 0 ? a0 : a1;
    } else {
      cb.source_area = region_area(w, region[0]);
    }
    const Limb& S = j.limb[src];
    cb.source_end = S.end, cb.source_cut = S.cut, cb.source_length = S.length;
    cb.source_left = (src == 0) == left0;
    {
      std::vector<char> vs(w.V.rows(), 0), vt(w.V.rows(), 0);
      for (std::size_t f = 0; f < w.F.size(); ++f)
        for (const int v : w.F[f]) {
          if (region[src][f]) vs[v] = 1;
          if (!j.synthesize && region[1 - src][f]) vt[v] = 1;
        }
      cb.source_vertices = static_cast<int>(std::count(vs.begin(), vs.end(), 1));
      cb.removed_vertices = static_cast<int>(std::count(vt.begin(), vt.end(), 1));
    }
    // The reflection: across the local plane at the source's join. Not moved to the target's
    // join: where the skeletonizer puts joining nodes differs between the sides by a few
    // nodes even on exactly symmetric attachments (the generated figures), and the mirror
    // image of the source is what a copy means.
    Reflection R;
    R.p = pos(g, S.join);
    R.n = normal_at(S.join);
    R = torso_plane(S, R);
    MatX3d PV;
    std::vector<Tri> PF;
    std::vector<int> piece_copy_of;
    mirrored_piece(w, region[src], R, PV, PF, piece_copy_of);
    // The body: the target limb cut away and capped.
    Mesh mb, mp, out;
    std::string failure;
    try {
      failure = cut_and_cap(w, j.synthesize ? nullptr : &region[1 - src], mb, w_clean);
      if (failure.empty() && (!to_cgal(PV, PF, mp) || PMP::does_self_intersect(mp)))
        failure = "the limb's surface patch intersects itself";
      // Close the copy: a cone into the body (the union hides it), at the chosen depth, then
      // at half of it; else CGAL's hole filling (a cap at the cut, which the union shows where
      // it is outside the body).
      if (failure.empty()) {
        const int apex = static_cast<int>(PV.rows()) - 1;
        const Vec3 cut = pos(g, S.cut);
        bool closed = false;
        for (const double depth : {1.0, 0.5}) {
          PV.row(apex) = R.apply(cut + depth * (S.apex - cut)).transpose();
          if (to_cgal(PV, with_cone(PF, apex), mp) && CGAL::is_closed(mp) && !PMP::does_self_intersect(mp)) {
            closed = true;
            break;
          }
        }
        if (!closed && to_cgal(PV, PF, mp)) {
          fill_holes(mp);
          closed = CGAL::is_closed(mp) && !PMP::does_self_intersect(mp);
          if (closed) r.warnings.push_back("copy: " + what + ": the copy is capped at the cut (a cone into the body "
                                           "intersected it)");
        }
        if (!closed) failure = "the copy could not be closed without self-intersections";
      }
      const int cc_before = failure.empty() ? components(mb) : 0;
      if (failure.empty() &&
          !PMP::corefine_and_compute_union(mb, mp, out, CGAL::parameters::throw_on_self_intersection(true),
                                           CGAL::parameters::throw_on_self_intersection(true)))
        failure = "the union is not a manifold";
      if (failure.empty() && components(out) != cc_before) failure = "the copy does not touch the body";
      // Corefinement rounds intersection points to doubles (Epick), and that can make the
      // result intersect itself along the new seam. With the repair on, the seam is repaired
      // as the input is (CGAL's remove_self_intersections); a limb whose union stays
      // self-intersecting is not taken, so the output stays valid.
      if (failure.empty() && PMP::does_self_intersect(out)) {
        bool repaired = false;
        if (opt.repair_self_intersections) {
          Mesh fixed = out;
          repaired = remove_intersections(fixed) && components(fixed) == cc_before;
          if (repaired) {
            out = std::move(fixed);
            r.warnings.push_back(
                "copy: " + what +
                ": the union intersected itself where it was rounded; repaired there");
          }
        }
        if (!repaired) failure = "the union intersects itself";
      }
    } catch (const std::exception& e) {
      failure = std::string("CGAL: ") + e.what();
    }
    if (!failure.empty()) {
      r.warnings.push_back("copy: " + what + " skipped: " + failure);
      continue;
    }
    PositionIndex index;
    for (int v = 0; v < w.V.rows(); ++v) index.add(w.V.row(v).transpose(), {w.origin[v], w.copy_of[v]});
    for (int v = 0; v < PV.rows(); ++v) index.add(PV.row(v).transpose(), {-1, piece_copy_of[v]});
    index.finish();
    w = from_cgal(out, index);
    r.copied.push_back(cb);
  }
  r.seconds.surgery = clock.seconds();

  // Output and maps.
  canonical_order(w);
  const int nv = static_cast<int>(w.V.rows());
  r.mesh.V = w.V;
  r.mesh.F.resize(static_cast<long>(w.F.size()), 3);
  for (std::size_t f = 0; f < w.F.size(); ++f)
    r.mesh.F.row(static_cast<long>(f)) << w.F[f][0], w.F[f][1], w.F[f][2];
  r.vertex_map_old_to_new.assign(static_cast<std::size_t>(mesh.num_vertices()), -1);
  for (int v = 0; v < nv; ++v)
    if (w.origin[v] >= 0 && r.vertex_map_old_to_new[w.origin[v]] < 0) r.vertex_map_old_to_new[w.origin[v]] = v;
  r.vertex_map_new_to_old = w.origin;
  r.copy_of = w.copy_of;
  r.symmetric_map.resize(static_cast<std::size_t>(nv));
  std::iota(r.symmetric_map.begin(), r.symmetric_map.end(), 0);
  for (int v = 0; v < nv; ++v)
    if (w.copy_of[v] >= 0) {
      const int s = r.vertex_map_old_to_new[w.copy_of[v]];
      if (s >= 0) r.symmetric_map[v] = s, r.symmetric_map[s] = v;
    }
  r.seconds.total = total.seconds();
  report_progress(opt.progress, "copy", 1);
  return r;
}

}  // namespace skelsym

// ---------------------------------------------------------------------------------------
// Unused segments (unused_segments.h): the same limbs, planes and surgery as copy mode, so
// that what average mode removes is what copy mode would double.

namespace skelsym {

UnusedSegmentResult remove_unused_segments(const SurfaceMesh& mesh, const SkeletonGraph& skeleton,
                                           const std::vector<int>& backbone, const std::vector<EndNodePair>& pairs,
                                           const UnusedSegmentOptions& uo) {
  const SymmetrizeOptions so;  // average mode's defaults for bones and weights
  detail::SkinningCache cache{so.skinning, so.bone_tolerance, std::nullopt};
  return detail::remove_unused_segments(mesh, skeleton, backbone, pairs, uo, cache);
}

UnusedSegmentResult detail::remove_unused_segments(const SurfaceMesh& mesh, const SkeletonGraph& skeleton_in,
                                                   const std::vector<int>& backbone,
                                                   const std::vector<EndNodePair>& pairs,
                                                   const UnusedSegmentOptions& uo, SkinningCache& cache) {
  Stopwatch clock;
  const std::string who = "remove_unused_segments";
  detail::check_symmetrize_inputs(mesh, skeleton_in, who);
  if (!(uo.body_radius_factor > 1.0) || !(uo.min_lateral_fraction >= 0) || !(uo.free_tip_radii >= 0) ||
      !(uo.tangent_window_radii >= 0) || !(uo.min_lateral_root >= 0))
    throw InvalidInput(who + ": body_radius_factor must be > 1, the other fractions >= 0");
  CopyOptions opt;
  opt.correspondence = uo.correspondence;
  opt.body_radius_factor = uo.body_radius_factor;
  opt.min_lateral_fraction = uo.min_lateral_fraction;
  opt.free_tip_radii = uo.free_tip_radii;
  opt.tangent_window_radii = uo.tangent_window_radii;

  UnusedSegmentResult r;
  const SkeletonCorrespondence c = match_skeleton_sides(skeleton_in, backbone, pairs, opt.correspondence);
  const std::vector<int> vertex_node = vertex_nodes(skeleton_in, mesh.V);
  const SkeletonGraph g = with_radius(skeleton_in, mesh.V, vertex_node);
  const int nn = g.num_nodes();
  const KeyGraph kg = key_graph(g);
  const auto adj = adjacency_lists(g);
  const HangingSubtrees hs = hanging_subtrees(g, backbone);
  const PlaneNormals planes = plane_normals(g, adj, kg, hs, c, backbone, opt, who);
  std::vector<char> paired(static_cast<std::size_t>(nn), 0);
  for (const EndNodePair& p : pairs) {
    if (p.a_node >= 0 && p.a_node < nn) paired[p.a_node] = 1;
    if (p.b_node >= 0 && p.b_node < nn) paired[p.b_node] = 1;
  }

  struct Cut {
    Limb limb;
    bool on_limb = false;
    int anchor = -1;  // the node just inside the cut (kept): cap vertices are assigned to it
  };
  std::vector<Cut> cuts;
  std::vector<char> in_pair_limb(static_cast<std::size_t>(nn), 0), taken(static_cast<std::size_t>(nn), 0);
  auto anchor_of = [](const Limb& L) {
    const auto at = std::find(L.path.begin(), L.path.end(), L.cut);
    return at == L.path.begin() ? L.path.front() : *(at - 1);
  };

  // Extra branches on a paired limb whose partner is a single branch (a claw on one arm).
  for (std::size_t k = 0; k < c.pairs.size(); ++k) {
    const std::array<Limb, 2>& limb = planes.pair_limbs[k];
    for (int s = 0; s < 2; ++s)
      if (limb[s].ok)
        for (int n = 0; n < nn; ++n) in_pair_limb[n] |= limb[s].nodes[n];
    for (int s = 0; s < 2; ++s) {
      const Limb& A = limb[s];
      const Limb& B = limb[1 - s];
      if (!A.ok || !B.ok || B.end_nodes != 1 || A.end_nodes <= 1) continue;
      for (int e = 0; e < nn; ++e) {
        if (!A.nodes[e] || kg.degree[e] != 1 || paired[e] || taken[e]) continue;
        // Its own branch: from the first junction met walking towards the limb's join.
        const std::vector<int> in = shortest_path(g, e, A.join);
        int j = -1;
        for (std::size_t i = 1; i < in.size() && j < 0; ++i)
          if (kg.degree[in[i]] >= 3) j = in[i];
        if (j < 0 || hs.path_position[j] >= 0) continue;
        Limb L = make_limb(g, adj, kg, hs, j, e, {}, opt);
        if (!L.ok) {
          r.warnings.push_back("unused branch to node " + std::to_string(e) + " kept: " + L.why);
          continue;
        }
        bool clash = false;
        for (int n = 0; n < nn && !clash; ++n) clash = L.nodes[n] && (paired[n] || taken[n]);
        if (clash) continue;
        for (int n = 0; n < nn; ++n) taken[n] |= L.nodes[n];
        Cut cut;
        cut.anchor = anchor_of(L);
        cut.limb = std::move(L);
        cut.on_limb = true;
        cuts.push_back(std::move(cut));
      }
    }
  }
  // Its mirror image on the partner limb must be free: the skeleton may have missed the
  // partner's branch (CGAL cow: one ear found beside a horn, the other ear not), and then the
  // partner's surface is there. The image is the intrinsic one (SkeletonMirror, through the
  // limb bone at the branch's junction), so it follows the partner limb's pose.
  // The vertex nearest to a point, by a scan: the test asks it for a few tips' images only,
  // and a k-d tree of the mesh cost more to build than the scans take (2 ms of camel's 15).
  auto nearest_vertex = [&mesh](const Vec3& p) {
    int best = -1;
    double d = std::numeric_limits<double>::infinity();
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      const double e = (mesh.V.row(v).transpose() - p).squaredNorm();
      if (e < d) d = e, best = v;
    }
    return best;
  };
  const SymmetrizeOptions so;                       // average mode's defaults for the planes
  std::unique_ptr<BoneSet> bone_set;                // built when first needed
  auto bones_of = [&]() -> const BoneSet& {
    if (!bone_set)
      bone_set = std::make_unique<BoneSet>(skeleton_bones(g, kg, g.normalization.length_from_unit(cache.bone_tolerance)));
    return *bone_set;
  };
  if (!cuts.empty()) {
    const BoneSet& bones = bones_of();
    const SkeletonMirror mirror(g, c, bones);
    std::vector<Cut> kept_cuts;
    for (Cut& cut : cuts) {
      const Limb& L = cut.limb;
      const Vec3 tip = pos(g, L.end);
      bool occupied = false;
      for (const int b : bones.node_bones[L.path.front()]) {
        const int probe = bone_probe_node(bones.bones[static_cast<std::size_t>(b)]);
        if (hs.path_position[probe] >= 0 || L.nodes[probe]) continue;  // a bone of the limb itself
        Vec3 image;
        if (!mirror.reflect(tip, b, image)) continue;
        const int near = nearest_vertex(image);
        occupied = near >= 0 && (mesh.V.row(near).transpose() - image).norm() < opt.free_tip_radii * L.radius;
        break;
      }
      if (occupied) {
        r.warnings.push_back("unused branch to node " + std::to_string(L.end) +
                             " kept: its mirror image on the partner limb is occupied (a branch the skeleton missed?)");
        for (int n = 0; n < nn; ++n)
          if (L.nodes[n]) taken[n] = 0;
        continue;
      }
      kept_cuts.push_back(std::move(cut));
    }
    cuts = std::move(kept_cuts);
  }

  // Lateral unpaired branches off the backbone's interior with nothing at their mirror image.
  struct Lateral {
    int end, join;
    double side;  // signed distance of the tip from the local plane
    bool along_backbone;
  };
  std::vector<Lateral> unpaired;
  for (const int e : hs.end_nodes) {
    const int join = hs.joining_node[e];
    if (join < 0 || join == backbone.front() || join == backbone.back() || paired[e] || in_pair_limb[e]) continue;
    unpaired.push_back({e, join, planes.side(join, pos(g, e)), false});
  }
  // P's own end branches (from an end of P to the first junction on it), as in copy mode: an
  // end of P matches itself with affinity 1 (A.2), so the backbone search runs P through a
  // lateral limb whose partner is missing (measured on generated figures with one arm or leg
  // removed: docs/symmetrize.md). Removing it shortens P.
  for (const bool front : {true, false}) {
    if (backbone.size() < 3) break;
    const int e = front ? backbone.front() : backbone.back();
    if (kg.degree[e] != 1 || paired[e]) continue;
    for (std::size_t i = 1; i + 1 < backbone.size(); ++i) {
      const int n = backbone[front ? i : backbone.size() - 1 - i];
      if (kg.degree[n] >= 3) {
        unpaired.push_back({e, n, planes.side(n, pos(g, e)), true});
        break;
      }
    }
  }
  // Each candidate's limb (beyond where it leaves the body) and whether it is lateral: its
  // tip farther from the local plane than `min_lateral_fraction` × the limb's length.
  std::vector<Limb> cand_limb(unpaired.size());
  std::vector<char> lateral(unpaired.size(), 0);
  for (std::size_t i = 0; i < unpaired.size(); ++i) {
    const Lateral& u = unpaired[i];
    cand_limb[i] = make_limb(g, adj, kg, hs, u.join, u.end, {}, opt, u.along_backbone);
    const Limb& L = cand_limb[i];
    bool clash = !L.ok;
    for (int n = 0; n < nn && !clash; ++n) clash = L.nodes[n] && in_pair_limb[n];
    lateral[i] = !clash && L.length > 0 && std::abs(u.side) >= opt.min_lateral_fraction * L.length &&
                 std::abs(planes.side(u.join, pos(g, L.cut))) >= uo.min_lateral_root * g.radius[u.join];
  }
  // Cheap rejections first, on the pairs' plane: a lateral unpaired branch on the other side
  // at about the same place along P may be its partner, missed by the matching (removing either
  // would lose a real part); and a surface at the tip's mirror image is an unmatched partner.
  auto occupied_at = [&](const Vec3& image, const Limb& L) {
    if (!image.allFinite()) return false;
    const int near = nearest_vertex(image);
    return near >= 0 && (mesh.V.row(near).transpose() - image).norm() < opt.free_tip_radii * L.radius;
  };
  auto keep = [&](std::size_t i, const std::string& why) {
    r.warnings.push_back("unused branch to node " + std::to_string(unpaired[i].end) + " kept: " + why);
  };
  std::vector<char> survivor(unpaired.size(), 0);
  for (std::size_t i = 0; i < unpaired.size(); ++i) {
    const Lateral& u = unpaired[i];
    const Limb& L = cand_limb[i];
    if (!L.ok) {
      keep(i, L.why);
      continue;
    }
    if (!lateral[i]) continue;  // central (its own mirror image), or part of a paired limb
    const double a = hs.path_arclength[static_cast<std::size_t>(hs.path_position[u.join])];
    bool partner = false;
    for (std::size_t k = 0; k < unpaired.size(); ++k) {
      const Lateral& o = unpaired[k];
      if (k == i || !lateral[k] || (o.side > 0) == (u.side > 0)) continue;
      const double ao = hs.path_arclength[static_cast<std::size_t>(hs.path_position[o.join])];
      partner |= std::abs(ao - a) <= 0.5 * L.length + g.radius[u.join];
    }
    const Vec3 tip = pos(g, u.end);
    if (partner)
      keep(i, "an unpaired branch on the other side may be its partner");
    else if (occupied_at(tip - 2.0 * planes.side(u.join, tip) * planes.at(u.join), L))
      keep(i, "its mirror image is occupied (an unmatched partner?)");
    else
      survivor[i] = 1;
  }
  // Confirmed on the torso's own plane: the pairs' plane tilts with posed limbs (TOSCA horse0,
  // wolf0 and wolf1 had their noses and ears taken for lateral parts by it), so a candidate
  // must be lateral across the centre plane that average mode itself uses, refined on the
  // surface (SkeletonMirror::refine_centre_planes with average mode's defaults), and its mirror
  // image across that plane free too. Only computed when a candidate is left.
  if (std::find(survivor.begin(), survivor.end(), 1) != survivor.end() && uo.confirm_on_surface) {
    const BoneSet& bones = bones_of();
    // g is the input skeleton with radii added (positions and samples the same), so these are
    // the weights average mode computes for the input; it reuses them if nothing is removed.
    SkinningOptions skinning = cache.skinning;
    skinning.threads = uo.threads;
    if (!cache.weights) cache.weights = bone_weights(mesh.V, mesh.F, g, bones, skinning);
    const BoneWeights& bw = *cache.weights;
    // The candidates' own surface is left out of the fit: where P runs through a lone limb,
    // that limb is skinned to centre bones and turned the plane towards itself (generated
    // quadrupeds with a front leg removed: 0.5 → 0.04–0.2 of its length off the plane).
    std::vector<int> fit_bone = bw.heaviest;
    std::vector<char> candidate_node(static_cast<std::size_t>(nn), 0);
    for (std::size_t i = 0; i < unpaired.size(); ++i)
      if (lateral[i])
        for (int n = 0; n < nn; ++n) candidate_node[n] |= cand_limb[i].nodes[n];
    for (std::size_t v = 0; v < fit_bone.size(); ++v)
      if (candidate_node[vertex_node[v]]) fit_bone[v] = -1;
    // Only the planes at the survivors' joins are read below (through the bones there), so
    // only the torso bins those are interpolated from are fitted (camel: 2 of 6 bins). Without
    // the turned starts (`centre_plane_spin_steps`) of average mode's planes: with them, a
    // branch that CGAL elephant.off keeps was found unused and removed (115 of its 2,775
    // vertices; measured 2026-12-24), and this test was tuned on the planes without them.
    std::vector<char> needed(static_cast<std::size_t>(nn), 0);
    for (std::size_t i = 0; i < unpaired.size(); ++i)
      if (survivor[i])
        for (const int b : bones.node_bones[unpaired[i].join])
          for (const int n : bones.bones[static_cast<std::size_t>(b)].nodes)
            needed[static_cast<std::size_t>(n)] = 1;
    SkeletonMirror mirror(g, c, bones);
    mirror.refine_centre_planes(mesh.V, fit_bone, so.centre_plane_bins, so.centre_plane_rounds,
                                so.centre_plane_max_turn_deg, so.centre_plane_root_fraction,
                                so.centre_plane_max_vertices, uo.threads, &needed);
    // Distance from the plane of a centre bone at the joining node: half the way to its image.
    // The bone is on P and not in the limb (P may run through it).
    auto off_plane = [&](int join, const Limb& L, const Vec3& x, Vec3* image_out = nullptr) {
      for (const int b : bones.node_bones[join]) {
        const Bone& bone = bones.bones[static_cast<std::size_t>(b)];
        const int probe = bone_probe_node(bone);
        if (hs.path_position[probe] < 0 || L.nodes[probe]) continue;
        Vec3 image;
        if (mirror.reflect(x, b, image)) {
          if (image_out) *image_out = image;
          return 0.5 * (x - image).norm();
        }
      }
      return std::numeric_limits<double>::infinity();  // no centre bone: keep the first test
    };
    for (std::size_t i = 0; i < unpaired.size(); ++i) {
      if (!survivor[i]) continue;
      const Lateral& u = unpaired[i];
      const Limb& L = cand_limb[i];
      Vec3 image = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
      survivor[i] = off_plane(u.join, L, pos(g, u.end), &image) >= opt.min_lateral_fraction * L.length &&
                    off_plane(u.join, L, pos(g, L.cut)) >= uo.min_lateral_root * g.radius[u.join];
      if (survivor[i] && occupied_at(image, L)) {
        keep(i, "its mirror image is occupied (an unmatched partner?)");
        survivor[i] = 0;
      }
    }
  }
  for (std::size_t i = 0; i < unpaired.size(); ++i) {
    if (!survivor[i]) continue;
    const Lateral& u = unpaired[i];
    if (taken[u.end]) continue;
    Limb L = cand_limb[i];
    bool clash = false;
    for (int n = 0; n < nn && !clash; ++n) clash = L.nodes[n] && taken[n];
    if (clash) continue;
    if (u.along_backbone) {
      // What stays of P must be a path of at least two nodes.
      int left = 0;
      for (const int n : backbone) left += !L.nodes[n] && !taken[n];
      if (left < 2) continue;
    }
    for (int m = 0; m < nn; ++m) taken[m] |= L.nodes[m];
    Cut cut;
    cut.anchor = anchor_of(L);
    cut.limb = std::move(L);
    cuts.push_back(std::move(cut));
  }

  auto unchanged = [&] {
    r.mesh = mesh;
    r.skeleton = skeleton_in;
    r.backbone = backbone;
    r.pairs = pairs;
    r.node_old_to_new.resize(static_cast<std::size_t>(nn));
    std::iota(r.node_old_to_new.begin(), r.node_old_to_new.end(), 0);
    r.vertex_map_old_to_new.resize(static_cast<std::size_t>(mesh.num_vertices()));
    std::iota(r.vertex_map_old_to_new.begin(), r.vertex_map_old_to_new.end(), 0);
    r.vertex_map_new_to_old = r.vertex_map_old_to_new;
    r.seconds = clock.seconds();
    return r;
  };
  if (cuts.empty()) return unchanged();

  // Surgery, one branch at a time on the current surface.
  Work w = work_of(mesh);
  bool closed_input = false;
  int pieces = 0;
  {
    Mesh m0;
    if (to_cgal(w.V, w.F, m0)) {
      closed_input = CGAL::is_closed(m0);
      pieces = components(m0);
    }
  }
  std::vector<char> removed_node(static_cast<std::size_t>(nn), 0);
  std::vector<int> anchors;
  for (const Cut& cut : cuts) {
    const Limb& L = cut.limb;
    const std::string what = "unused branch to node " + std::to_string(L.end);
    bool ok = false;
    const std::vector<char> region = limb_faces(w, vertex_node, L, ok);
    if (!ok) {
      r.warnings.push_back(what + " kept: no clean surface patch");
      continue;
    }
    Mesh mb;
    std::string failure;
    try {
      failure = cut_and_cap(w, &region, mb, false);
      if (failure.empty() && closed_input && !CGAL::is_closed(mb)) failure = "the capped surface is open";
      if (failure.empty() && components(mb) != pieces) failure = "the cut splits the surface";
    } catch (const std::exception& e) {
      failure = std::string("CGAL: ") + e.what();
    }
    if (!failure.empty()) {
      r.warnings.push_back(what + " kept: " + failure);
      continue;
    }
    RemovedSegment rs;
    rs.end_node = L.end, rs.cut_node = L.cut, rs.on_limb = cut.on_limb, rs.length = L.length;
    rs.area = region_area(w, region);
    PositionIndex index;
    for (int v = 0; v < w.V.rows(); ++v) index.add(w.V.row(v).transpose(), {w.origin[v], -1});
    index.finish();
    const int kept_before = static_cast<int>(std::count_if(w.origin.begin(), w.origin.end(), [](int o) { return o >= 0; }));
    w = from_cgal(mb, index);
    const int kept_after = static_cast<int>(std::count_if(w.origin.begin(), w.origin.end(), [](int o) { return o >= 0; }));
    rs.removed_vertices = kept_before - kept_after;
    for (int n = 0; n < nn; ++n) removed_node[n] |= L.nodes[n];
    anchors.push_back(cut.anchor);
    r.removed.push_back(rs);
  }

  if (r.removed.empty()) return unchanged();
  r.node_old_to_new.resize(static_cast<std::size_t>(nn));

  if (mesh.has_uv() || mesh.has_normals() || mesh.has_vertex_colors() || mesh.has_face_colors() || !mesh.materials.empty())
    r.warnings.push_back("unused segments removed: the surface was cut and capped, so its UVs, normals, colours "
                         "and materials are dropped (--keep-unused keeps them)");
  // The trimmed surface, kept vertices first in input order.
  canonical_order(w);
  const int nv = static_cast<int>(w.V.rows());
  r.mesh.V = w.V;
  r.mesh.F.resize(static_cast<long>(w.F.size()), 3);
  for (std::size_t f = 0; f < w.F.size(); ++f) r.mesh.F.row(static_cast<long>(f)) << w.F[f][0], w.F[f][1], w.F[f][2];
  r.vertex_map_old_to_new.assign(static_cast<std::size_t>(mesh.num_vertices()), -1);
  for (int v = 0; v < nv; ++v)
    if (w.origin[v] >= 0) r.vertex_map_old_to_new[w.origin[v]] = v;
  r.vertex_map_new_to_old = w.origin;

  // The trimmed skeleton: removed nodes dropped, the rest renumbered in order.
  int m = 0;
  for (int n = 0; n < nn; ++n) r.node_old_to_new[n] = removed_node[n] ? -1 : m++;
  SkeletonGraph& s = r.skeleton;
  s.dimension = skeleton_in.dimension;
  s.normalization = skeleton_in.normalization;
  s.positions.resize(m, 3);
  if (skeleton_in.radius.size() == nn) s.radius.resize(m);
  if (skeleton_in.sdf.size() == nn) s.sdf.resize(m);
  for (int n = 0; n < nn; ++n) {
    const int t = r.node_old_to_new[n];
    if (t < 0) continue;
    s.positions.row(t) = skeleton_in.positions.row(n);
    if (s.radius.size()) s.radius[t] = skeleton_in.radius[n];
    if (s.sdf.size()) s.sdf[t] = skeleton_in.sdf[n];
  }
  for (const auto& e : skeleton_in.edges) {
    const int a = r.node_old_to_new[e[0]], b = r.node_old_to_new[e[1]];
    if (a >= 0 && b >= 0) s.edges.push_back({std::min(a, b), std::max(a, b)});
  }
  if (skeleton_in.has_samples()) {
    // Every output vertex to one node: its input node where that was kept, else (a cap vertex,
    // or a vertex at the cut whose node went) the nearest cut's anchor.
    s.samples.assign(static_cast<std::size_t>(m), {});
    for (int v = 0; v < nv; ++v) {
      int node = w.origin[v] >= 0 ? r.node_old_to_new[vertex_node[w.origin[v]]] : -1;
      if (node < 0) {
        double best = std::numeric_limits<double>::infinity();
        for (const int a : anchors) {
          const double d = (w.V.row(v) - g.positions.row(a)).squaredNorm();
          if (d < best) best = d, node = r.node_old_to_new[a];
        }
      }
      s.samples[static_cast<std::size_t>(node)].push_back(v);
    }
  }
  // P loses the end branches that were removed (a contiguous piece at either end).
  for (const int n : backbone)
    if (r.node_old_to_new[n] >= 0) r.backbone.push_back(r.node_old_to_new[n]);
  const auto trimmed_adj = adjacency_lists(s);
  for (std::size_t i = 1; i < r.backbone.size(); ++i) {
    const auto& nb = trimmed_adj[r.backbone[i - 1]];
    if (std::find(nb.begin(), nb.end(), r.backbone[i]) == nb.end())
      throw SolverError(who + ": the backbone lost an interior piece");
  }
  for (EndNodePair p : pairs) {
    p.a_node = r.node_old_to_new[p.a_node];
    p.b_node = r.node_old_to_new[p.b_node];
    if (p.a_node < 0 || p.b_node < 0) throw SolverError(who + ": a removed segment held a pair");
    r.pairs.push_back(p);
  }
  r.seconds = clock.seconds();
  return r;
}

}  // namespace skelsym
