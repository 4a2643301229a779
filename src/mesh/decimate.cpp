// OpenMesh's decimater (light to compile, unlike CGAL's edge-collapse package).
#include "skelsym/mesh/decimate.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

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
  FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
};
using OMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

// Multi-source Dijkstra over the input's edge graph from the kept vertices.
std::vector<int> geodesic_voronoi(const SurfaceMesh& mesh, const std::vector<int>& seeds_input,
                                  int num_seeds) {
  const int n = mesh.num_vertices();
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(n));
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      adj[static_cast<std::size_t>(a)].push_back(b);
      adj[static_cast<std::size_t>(b)].push_back(a);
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
    for (const int w : adj[static_cast<std::size_t>(v)]) {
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

  // ModNormalFlipping compares against the current face normals: they must be computed
  // first, or it judges collapses by uninitialized memory (non-deterministic proxies).
  om.update_face_normals();

  OpenMesh::Decimater::DecimaterT<OMesh> decimater(om);
  OpenMesh::Decimater::ModQuadricT<OMesh>::Handle quadric;
  OpenMesh::Decimater::ModNormalFlippingT<OMesh>::Handle no_flip;
  decimater.add(quadric);
  decimater.add(no_flip);
  decimater.module(quadric).unset_max_err();
  decimater.initialize();
  decimater.decimate_to_faces(0, static_cast<std::size_t>(std::max(4, options.target_faces)));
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
