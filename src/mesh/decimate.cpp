// OpenMesh's decimater (light to compile, unlike CGAL's edge-collapse package).
#include "skelsym/mesh/decimate.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <algorithm>
#include <array>
#include <functional>
#include <limits>
#include <queue>
#include <string>
#include <utility>

#include "skelsym/core/exceptions.h"
#include "skelsym/core/stopwatch.h"

namespace skelsym {
namespace {

struct DoubleTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;   // OpenMesh's default is float (PITFALLS)
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Status);
};
using OMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

// Multi-source Dijkstra over the input's edge graph from the kept vertices.
std::vector<int> geodesic_voronoi(const SurfaceMesh& mesh, const std::vector<int>& seeds_input,
                                  int num_seeds) {
  const int n = mesh.num_vertices();
  // Edge graph in compressed rows (each face side both ways; a closed mesh lists every edge
  // twice per row, which the unique pass removes).
  std::vector<int> start(static_cast<std::size_t>(n) + 1, 0);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      ++start[static_cast<std::size_t>(mesh.F(f, k)) + 1];
      ++start[static_cast<std::size_t>(mesh.F(f, (k + 1) % 3)) + 1];
    }
  for (int v = 0; v < n; ++v) start[static_cast<std::size_t>(v) + 1] += start[static_cast<std::size_t>(v)];
  std::vector<int> adj(static_cast<std::size_t>(start.back()));
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int f = 0; f < mesh.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
        adj[static_cast<std::size_t>(fill[static_cast<std::size_t>(a)]++)] = b;
        adj[static_cast<std::size_t>(fill[static_cast<std::size_t>(b)]++)] = a;
      }
  }
  std::vector<int> end(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) {
    const auto first = adj.begin() + start[static_cast<std::size_t>(v)];
    std::sort(first, adj.begin() + start[static_cast<std::size_t>(v) + 1]);
    end[static_cast<std::size_t>(v)] = static_cast<int>(
        std::unique(first, adj.begin() + start[static_cast<std::size_t>(v) + 1]) - adj.begin());
  }
  std::vector<double> dist(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  std::vector<int> owner(static_cast<std::size_t>(n), -1);
  using Item = std::pair<double, std::pair<int, int>>;  // (distance, (owner, vertex)): ties by owner id
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (int s = 0; s < num_seeds; ++s) {
    const int v = seeds_input[static_cast<std::size_t>(s)];
    dist[static_cast<std::size_t>(v)] = 0.0;
    owner[static_cast<std::size_t>(v)] = s;
    queue.push({0.0, {s, v}});
  }
  while (!queue.empty()) {
    const auto [d, ov] = queue.top();
    queue.pop();
    const auto [o, v] = ov;
    if (d > dist[static_cast<std::size_t>(v)] || owner[static_cast<std::size_t>(v)] != o) continue;
    for (int j = start[static_cast<std::size_t>(v)]; j < end[static_cast<std::size_t>(v)]; ++j) {
      const int w = adj[static_cast<std::size_t>(j)];
      const double nd = d + (mesh.V.row(v) - mesh.V.row(w)).norm();
      auto& dw = dist[static_cast<std::size_t>(w)];
      auto& ow = owner[static_cast<std::size_t>(w)];
      if (nd < dw || (nd == dw && o < ow)) {
        dw = nd;
        ow = o;
        queue.push({nd, {o, w}});
      }
    }
  }
  return owner;
}

// Garland–Heckbert plane quadric as a symmetric 4×4 matrix: the squared distance to the
// planes it sums, at a point.
struct Quadric {
  std::array<double, 10> q{};  // upper triangle of [A b; bᵀ c], row by row
  void add_plane(const OMesh::Point& n, double d) {
    const double a = n[0], b = n[1], c = n[2];
    const double v[10] = {a * a, a * b, a * c, a * d, b * b, b * c, b * d, c * c, c * d, d * d};
    for (int i = 0; i < 10; ++i) q[static_cast<std::size_t>(i)] += v[i];
  }
  Quadric& operator+=(const Quadric& o) {
    for (std::size_t i = 0; i < 10; ++i) q[i] += o.q[i];
    return *this;
  }
  double error(const OMesh::Point& p) const {
    const double x = p[0], y = p[1], z = p[2];
    return q[0] * x * x + 2 * q[1] * x * y + 2 * q[2] * x * z + 2 * q[3] * x + q[4] * y * y +
           2 * q[5] * y * z + 2 * q[6] * y + q[7] * z * z + 2 * q[8] * z + q[9];
  }
};

// Halfedge collapses v0 → v1 in order of quadric error, until at most `target_faces` faces
// remain. The same rules as OpenMesh's Decimater with ModQuadric and ModNormalFlipping, which
// this replaced: there, TriConnectivity::is_collapse_ok allocated and compared strings on
// every call, and a 208k-face mesh took 4.6 s (1.1 s here, docs/benchmarks.md). A collapse
// must keep the mesh manifold (link condition: v0 and v1 share exactly the two opposite
// vertices, and no vertex drops to valence 2), must not touch the boundary, and must not
// turn any face that stays by 90° or more. Each vertex offers its cheapest collapse to one
// heap; entries carry a per-vertex stamp, stale ones are skipped, and ties go to the smaller
// vertex ids, so the result depends on the input only.
void collapse_to_faces(OMesh& om, int target_faces) {
  const auto nv = static_cast<std::size_t>(om.n_vertices());
  std::vector<Quadric> quadric(nv);
  for (const auto f : om.faces()) {
    std::array<OMesh::Point, 3> p;
    int k = 0;
    for (const auto v : om.fv_range(f)) p[static_cast<std::size_t>(k++)] = om.point(v);
    OMesh::Point n = OpenMesh::cross(p[1] - p[0], p[2] - p[0]);
    const double len = n.norm();
    if (!(len > 0.0)) continue;
    n /= len;
    const double d = -OpenMesh::dot(n, p[0]);
    for (const auto v : om.fv_range(f)) quadric[static_cast<std::size_t>(v.idx())].add_plane(n, d);
  }
  std::vector<char> on_boundary(nv, 0);
  for (const auto v : om.vertices()) on_boundary[static_cast<std::size_t>(v.idx())] = om.is_boundary(v);

  std::vector<int> valence(nv);
  for (const auto v : om.vertices()) valence[static_cast<std::size_t>(v.idx())] = static_cast<int>(om.valence(v));
  std::vector<int> mark(nv, -1);  // scratch for the link condition
  auto legal = [&](OMesh::HalfedgeHandle h) {
    const auto v0 = om.from_vertex_handle(h), v1 = om.to_vertex_handle(h);
    if (on_boundary[static_cast<std::size_t>(v0.idx())] || on_boundary[static_cast<std::size_t>(v1.idx())])
      return false;
    const auto vl = om.to_vertex_handle(om.next_halfedge_handle(h));
    const auto vr = om.to_vertex_handle(om.next_halfedge_handle(om.opposite_halfedge_handle(h)));
    if (vl == vr || valence[static_cast<std::size_t>(vl.idx())] <= 3 ||
        valence[static_cast<std::size_t>(vr.idx())] <= 3 ||
        valence[static_cast<std::size_t>(v0.idx())] + valence[static_cast<std::size_t>(v1.idx())] - 4 < 3)
      return false;
    for (const auto w : om.vv_range(v0)) mark[static_cast<std::size_t>(w.idx())] = v0.idx();
    int common = 0;
    for (const auto w : om.vv_range(v1))
      if (mark[static_cast<std::size_t>(w.idx())] == v0.idx() && ++common > 2) break;
    for (const auto w : om.vv_range(v0)) mark[static_cast<std::size_t>(w.idx())] = -1;
    if (common != 2) return false;
    // Faces around v0 that stay (the two on the edge vanish) must keep their orientation.
    const OMesh::Point p1 = om.point(v1);
    for (const auto f : om.vf_range(v0)) {
      std::array<OMesh::Point, 3> p;
      int k = 0, at = -1;
      bool has_v1 = false;
      for (const auto v : om.fv_range(f)) {
        if (v == v1) has_v1 = true;
        if (v == v0) at = k;
        p[static_cast<std::size_t>(k++)] = om.point(v);
      }
      if (has_v1) continue;
      const OMesh::Point before = OpenMesh::cross(p[1] - p[0], p[2] - p[0]);
      p[static_cast<std::size_t>(at)] = p1;
      const OMesh::Point after = OpenMesh::cross(p[1] - p[0], p[2] - p[0]);
      if (!(OpenMesh::dot(before, after) > 0.0)) return false;
    }
    return true;
  };

  struct Entry {
    double error;
    int v0, v1;
    unsigned stamp;
    bool operator>(const Entry& o) const {
      if (error != o.error) return error > o.error;
      if (v0 != o.v0) return v0 > o.v0;
      return v1 > o.v1;
    }
  };
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap;
  std::vector<unsigned> stamp(nv, 0);
  // A vertex offers its cheapest collapse. The legality test is the costly part and most
  // cheapest collapses are legal, so it is left to the pop (`checked` false); a collapse found
  // illegal there makes its vertex offer again, trying its collapses cheapest first.
  std::vector<std::pair<double, OMesh::HalfedgeHandle>> candidates;
  auto offer = [&](OMesh::VertexHandle v0, bool checked) {
    const auto i0 = static_cast<std::size_t>(v0.idx());
    ++stamp[i0];
    candidates.clear();
    for (const auto h : om.voh_range(v0)) {
      const auto v1 = om.to_vertex_handle(h);
      Quadric q = quadric[i0];
      q += quadric[static_cast<std::size_t>(v1.idx())];
      candidates.emplace_back(q.error(om.point(v1)), h);
    }
    std::sort(candidates.begin(), candidates.end(), [&](const auto& a, const auto& b) {
      if (a.first != b.first) return a.first < b.first;
      return om.to_vertex_handle(a.second).idx() < om.to_vertex_handle(b.second).idx();
    });
    for (const auto& [e, h] : candidates)
      if (!checked || legal(h)) {
        heap.push({e, v0.idx(), om.to_vertex_handle(h).idx(), stamp[i0]});
        return;
      }
  };
  for (const auto v : om.vertices()) offer(v, false);

  auto faces = static_cast<long>(om.n_faces());
  while (faces > target_faces && !heap.empty()) {
    const Entry top = heap.top();
    heap.pop();
    const auto v0 = OMesh::VertexHandle(top.v0), v1 = OMesh::VertexHandle(top.v1);
    if (top.stamp != stamp[static_cast<std::size_t>(top.v0)] || om.status(v0).deleted()) continue;
    const auto h = om.find_halfedge(v0, v1);
    if (!h.is_valid() || !legal(h)) {
      offer(v0, true);
      continue;
    }
    quadric[static_cast<std::size_t>(top.v1)] += quadric[static_cast<std::size_t>(top.v0)];
    const auto vl = om.to_vertex_handle(om.next_halfedge_handle(h));
    const auto vr = om.to_vertex_handle(om.next_halfedge_handle(om.opposite_halfedge_handle(h)));
    valence[static_cast<std::size_t>(top.v1)] += valence[static_cast<std::size_t>(top.v0)] - 4;
    --valence[static_cast<std::size_t>(vl.idx())];
    --valence[static_cast<std::size_t>(vr.idx())];
    om.collapse(h);
    faces -= 2;
    offer(v1, false);
    for (const auto w : om.vv_range(v1)) offer(w, false);
  }
}

}  // namespace

DecimateResult decimate(const SurfaceMesh& mesh, const DecimateOptions& options) {
  Stopwatch clock;
  OMesh om;
  std::vector<OMesh::VertexHandle> vh(static_cast<std::size_t>(mesh.num_vertices()));
  for (int i = 0; i < mesh.num_vertices(); ++i)
    vh[static_cast<std::size_t>(i)] = om.add_vertex(OMesh::Point(mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2)));
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const auto fh = om.add_face(vh[static_cast<std::size_t>(mesh.F(f, 0))],
                                vh[static_cast<std::size_t>(mesh.F(f, 1))],
                                vh[static_cast<std::size_t>(mesh.F(f, 2))]);
    if (!fh.is_valid())
      throw InvalidInput("decimation needs a manifold mesh; face " + std::to_string(f) +
                         " is non-manifold");
  }
  OpenMesh::VPropHandleT<int> source;
  om.add_property(source);
  for (int i = 0; i < mesh.num_vertices(); ++i) om.property(source, vh[static_cast<std::size_t>(i)]) = i;

  collapse_to_faces(om, std::max(4, options.target_faces));
  om.garbage_collection();

  DecimateResult result;
  result.proxy.V.resize(static_cast<Eigen::Index>(om.n_vertices()), 3);
  result.proxy_to_input.resize(om.n_vertices());
  for (const auto v : om.vertices()) {
    const auto i = static_cast<Eigen::Index>(v.idx());
    const int src = om.property(source, v);
    result.proxy_to_input[static_cast<std::size_t>(i)] = src;
    result.proxy.V.row(i) = mesh.V.row(src);  // exact: halfedge collapses do not move vertices
  }
  result.proxy.F.resize(static_cast<Eigen::Index>(om.n_faces()), 3);
  for (const auto f : om.faces()) {
    int k = 0;
    for (const auto v : om.fv_range(f)) result.proxy.F(f.idx(), k++) = v.idx();
  }
  result.input_to_proxy = geodesic_voronoi(mesh, result.proxy_to_input,
                                           static_cast<int>(result.proxy_to_input.size()));
  result.seconds = clock.seconds();
  return result;
}

}  // namespace skelsym
