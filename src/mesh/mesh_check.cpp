#include "skelsym/mesh/mesh_check.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include <Eigen/Geometry>

#include "skelsym/core/exceptions.h"

namespace skelsym {
namespace {

/// Union-find with path halving and union by size; enough for linear-time counting.
class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(n), size_(n, 1) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int find(int x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
  }

 private:
  std::vector<int> parent_;
  std::vector<int> size_;
};

void check_indices(const SurfaceMesh& mesh) {
  const int nv = mesh.num_vertices();
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int v = mesh.F(f, c);
      if (v < 0 || v >= nv) {
        std::ostringstream msg;
        msg << "face " << f << " refers to vertex " << v << ", but the mesh has " << nv
            << " vertices";
        throw InvalidInput(msg.str());
      }
    }
}

std::string plural(int n, const char* one, const char* many) {
  std::ostringstream s;
  s << n << ' ' << (n == 1 ? one : many);
  return s.str();
}

std::string plural(int n, const std::string& word) {
  return plural(n, word.c_str(), (word + "s").c_str());
}

}  // namespace

MeshCheck check_mesh(const SurfaceMesh& mesh, const MeshCheckOptions& options) {
  check_indices(mesh);
  const int nv = mesh.num_vertices();
  const int nf = mesh.num_faces();
  MeshCheck r;
  r.num_vertices = nv;
  r.num_faces = nf;

  // Degenerate faces and referenced vertices.
  std::vector<char> referenced(nv, 0);
  for (int f = 0; f < nf; ++f) {
    const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
    referenced[a] = referenced[b] = referenced[c] = 1;
    if (a == b || b == c || a == c) {
      ++r.degenerate_faces;
      continue;
    }
    const Vec3 pa = mesh.V.row(a).transpose(), pb = mesh.V.row(b).transpose(),
               pc = mesh.V.row(c).transpose();
    const double l2 = std::max({(pb - pa).squaredNorm(), (pc - pb).squaredNorm(),
                                (pa - pc).squaredNorm()});
    const double twice_area = (pb - pa).cross(pc - pa).norm();
    if (twice_area <= options.degenerate_relative_area * l2) ++r.degenerate_faces;
  }
  int used = 0;
  for (int v = 0; v < nv; ++v) used += referenced[v];
  r.isolated_vertices = nv - used;

  // Undirected edges by a counting sort on the smaller endpoint; within one bucket the larger
  // endpoint is looked up through a stamped slot array. Linear, and no hash-order dependence.
  // A half-edge h = 3 f + i runs from F(f, i) to F(f, i+1).
  std::vector<int> bucket_start(nv + 1, 0);
  for (int f = 0; f < nf; ++f)
    for (int i = 0; i < 3; ++i) {
      const int a = mesh.F(f, i), b = mesh.F(f, (i + 1) % 3);
      if (a != b) ++bucket_start[std::min(a, b) + 1];
    }
  std::partial_sum(bucket_start.begin(), bucket_start.end(), bucket_start.begin());
  std::vector<int> bucket(bucket_start[nv]);
  {
    std::vector<int> fill(bucket_start.begin(), bucket_start.end() - 1);
    for (int f = 0; f < nf; ++f)
      for (int i = 0; i < 3; ++i) {
        const int a = mesh.F(f, i), b = mesh.F(f, (i + 1) % 3);
        if (a != b) bucket[fill[std::min(a, b)]++] = 3 * f + i;
      }
  }

  // Corners (3 f + i = corner of F(f, i)) are united across each edge; the fans of a vertex
  // are then the distinct classes of its corners.
  DisjointSets corners(3 * nf);
  auto corner_of = [&](int h, int vertex) {
    const int f = h / 3, i = h % 3;
    return mesh.F(f, i) == vertex ? h : 3 * f + (i + 1) % 3;
  };
  for (int f = 0; f < nf; ++f)  // a repeated index is one corner, not two fans
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j)
        if (mesh.F(f, i) == mesh.F(f, j)) corners.unite(3 * f + i, 3 * f + j);

  DisjointSets boundary_sets(nv);
  std::vector<char> on_boundary(nv, 0);
  std::vector<int> stamp(nv, -1), slot(nv, -1);
  struct EdgeInfo {
    int first_halfedge;
    int faces;
    int forward;  // half-edges running lo -> hi
  };
  std::vector<EdgeInfo> edges;
  edges.reserve(bucket.size() / 2 + 1);
  for (int lo = 0; lo < nv; ++lo) {
    for (int k = bucket_start[lo]; k < bucket_start[lo + 1]; ++k) {
      const int h = bucket[k];
      const int a = mesh.F(h / 3, h % 3), b = mesh.F(h / 3, (h % 3 + 1) % 3);
      const int hi = a == lo ? b : a;
      if (stamp[hi] != lo) {
        stamp[hi] = lo;
        slot[hi] = static_cast<int>(edges.size());
        edges.push_back({h, 0, 0});
      }
      EdgeInfo& e = edges[slot[hi]];
      ++e.faces;
      if (a == lo) ++e.forward;
      if (e.first_halfedge != h) {
        corners.unite(corner_of(h, lo), corner_of(e.first_halfedge, lo));
        corners.unite(corner_of(h, hi), corner_of(e.first_halfedge, hi));
      }
    }
    for (int k = bucket_start[lo]; k < bucket_start[lo + 1]; ++k) {
      const int h = bucket[k];
      const int a = mesh.F(h / 3, h % 3), b = mesh.F(h / 3, (h % 3 + 1) % 3);
      const int hi = a == lo ? b : a;
      const EdgeInfo& e = edges[slot[hi]];
      if (e.first_halfedge != h || e.faces != 1) continue;
      boundary_sets.unite(lo, hi);
      on_boundary[lo] = on_boundary[hi] = 1;
    }
  }
  r.num_edges = static_cast<int>(edges.size());
  for (const EdgeInfo& e : edges) {
    if (e.faces == 1) ++r.boundary_edges;
    if (e.faces > 2) ++r.non_manifold_edges;
    if (e.faces == 2 && e.forward != 1) ++r.inconsistent_edges;
  }
  for (int v = 0; v < nv; ++v)
    if (on_boundary[v] && boundary_sets.find(v) == v) ++r.boundary_loops;

  std::vector<int> fan(nv, -1);
  std::vector<char> several_fans(nv, 0);
  for (int h = 0; h < 3 * nf; ++h) {
    const int v = mesh.F(h / 3, h % 3);
    const int root = corners.find(h);
    if (fan[v] < 0)
      fan[v] = root;
    else if (fan[v] != root)
      several_fans[v] = 1;
  }
  for (int v = 0; v < nv; ++v) r.non_manifold_vertices += several_fans[v];

  // Components through shared vertices.
  DisjointSets vertex_sets(nv);
  for (int f = 0; f < nf; ++f) {
    vertex_sets.unite(mesh.F(f, 0), mesh.F(f, 1));
    vertex_sets.unite(mesh.F(f, 0), mesh.F(f, 2));
  }
  for (int v = 0; v < nv; ++v)
    if (referenced[v] && vertex_sets.find(v) == v) ++r.components;

  if (nf > 0) {
    const Vec3 centre = mesh.V.colwise().mean().transpose();  // keeps the sum well-conditioned
    double six_volume = 0.0;
    for (int f = 0; f < nf; ++f) {
      const Vec3 a = mesh.V.row(mesh.F(f, 0)).transpose() - centre;
      const Vec3 b = mesh.V.row(mesh.F(f, 1)).transpose() - centre;
      const Vec3 c = mesh.V.row(mesh.F(f, 2)).transpose() - centre;
      six_volume += a.dot(b.cross(c));
    }
    r.signed_volume = six_volume / 6.0;
  }
  r.euler_characteristic = used - r.num_edges + nf;
  r.closed = nf > 0 && r.boundary_edges == 0 && r.non_manifold_edges == 0;
  r.manifold = r.non_manifold_edges == 0 && r.non_manifold_vertices == 0;
  r.oriented = r.inconsistent_edges == 0;
  if (r.closed && r.manifold && r.oriented)
    r.genus = (2 * r.components - r.euler_characteristic) / 2;
  r.ready_for_skeleton = r.closed && r.manifold && r.oriented && r.degenerate_faces == 0 &&
                         r.isolated_vertices == 0;
  return r;
}

std::string MeshCheck::summary() const {
  std::ostringstream s;
  s << plural(num_vertices, "vertex", "vertices") << ", " << plural(num_faces, "face")
    << ", " << plural(components, "component");
  if (closed)
    s << ", closed";
  else
    s << ", " << plural(boundary_edges, "boundary edge") << " in "
      << plural(boundary_loops, "loop");
  if (genus >= 0) s << ", genus " << genus;
  if (non_manifold_edges) s << ", " << plural(non_manifold_edges, "non-manifold edge");
  if (non_manifold_vertices)
    s << ", " << plural(non_manifold_vertices, "non-manifold vertex", "non-manifold vertices");
  if (isolated_vertices)
    s << ", " << plural(isolated_vertices, "isolated vertex", "isolated vertices");
  if (degenerate_faces) s << ", " << plural(degenerate_faces, "degenerate face");
  if (inconsistent_edges)
    s << ", " << plural(inconsistent_edges, "inconsistently oriented edge");
  return s.str();
}

std::vector<int> face_components(const SurfaceMesh& mesh) {
  check_indices(mesh);
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  DisjointSets sets(nv);
  for (int f = 0; f < nf; ++f) {
    sets.unite(mesh.F(f, 0), mesh.F(f, 1));
    sets.unite(mesh.F(f, 0), mesh.F(f, 2));
  }
  std::vector<int> label(nv, -1), component(nf);
  int next = 0;
  for (int f = 0; f < nf; ++f) {
    const int root = sets.find(mesh.F(f, 0));
    if (label[root] < 0) label[root] = next++;
    component[f] = label[root];
  }
  return component;
}

SurfaceMesh extract_faces(const SurfaceMesh& mesh, const std::vector<int>& faces,
                          std::vector<int>* to_input_vertex) {
  check_indices(mesh);
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  for (int f : faces)
    if (f < 0 || f >= nf) {
      std::ostringstream msg;
      msg << "extract_faces: face " << f << " out of range (mesh has " << nf << " faces)";
      throw InvalidInput(msg.str());
    }
  std::vector<int> new_index(nv, -1);
  for (int f : faces)
    for (int c = 0; c < 3; ++c) new_index[mesh.F(f, c)] = 0;
  std::vector<int> old_index;
  for (int v = 0; v < nv; ++v)
    if (new_index[v] == 0) {
      new_index[v] = static_cast<int>(old_index.size());
      old_index.push_back(v);
    }

  SurfaceMesh out;
  const int m = static_cast<int>(faces.size());
  const int k = static_cast<int>(old_index.size());
  out.V.resize(k, 3);
  for (int i = 0; i < k; ++i) out.V.row(i) = mesh.V.row(old_index[i]);
  if (mesh.has_vertex_colors()) {
    out.VC.resize(k, 4);
    for (int i = 0; i < k; ++i) out.VC.row(i) = mesh.VC.row(old_index[i]);
  }
  out.F.resize(m, 3);
  for (int i = 0; i < m; ++i)
    for (int c = 0; c < 3; ++c) out.F(i, c) = new_index[mesh.F(faces[i], c)];
  auto pick_rows = [&](const auto& src, auto& dst) {
    dst.resize(m, src.cols());
    for (int i = 0; i < m; ++i) dst.row(i) = src.row(faces[i]);
  };
  if (mesh.has_face_colors()) pick_rows(mesh.FC, out.FC);
  if (mesh.has_uv()) {
    out.UV = mesh.UV;
    pick_rows(mesh.FUV, out.FUV);
  }
  if (mesh.has_normals()) {
    out.N = mesh.N;
    pick_rows(mesh.FN, out.FN);
  }
  auto pick = [&](const std::vector<int>& src, std::vector<int>& dst) {
    if (static_cast<int>(src.size()) != nf) return;
    dst.resize(m);
    for (int i = 0; i < m; ++i) dst[i] = src[faces[i]];
  };
  pick(mesh.face_source, out.face_source);
  pick(mesh.face_material, out.face_material);
  out.material_library = mesh.material_library;
  out.materials = mesh.materials;
  if (to_input_vertex) *to_input_vertex = old_index;
  return out;
}

}  // namespace skelsym
