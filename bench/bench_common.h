#pragma once
// Helpers shared by the benchmark programs.

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "skelsym/core/surface_mesh.h"
#include "skelsym/io/mesh_io.h"

namespace skelsym::bench {

/// Median of the values (0 for none).
inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

// A SurfaceMesh from vertex and triangle lists.
inline SurfaceMesh mesh_from(const std::vector<Vec3>& V, const std::vector<std::array<int, 3>>& F) {
  SurfaceMesh out;
  out.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i) out.V.row(static_cast<Eigen::Index>(i)) = V[i].transpose();
  out.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t f = 0; f < F.size(); ++f)
    for (int k = 0; k < 3; ++k) out.F(static_cast<Eigen::Index>(f), k) = F[f][static_cast<std::size_t>(k)];
  return out;
}

// 1-to-4 midpoint subdivision: same surface, 4x the faces (to reach ~100k vertices).
inline SurfaceMesh subdivide(const SurfaceMesh& m) {
  std::map<std::pair<int, int>, int> mid;
  std::vector<Vec3> V;
  for (int i = 0; i < m.num_vertices(); ++i) V.push_back(m.V.row(i).transpose());
  auto midpoint = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    auto it = mid.find(key);
    if (it != mid.end()) return it->second;
    V.push_back(0.5 * (V[static_cast<std::size_t>(a)] + V[static_cast<std::size_t>(b)]));
    const int id = static_cast<int>(V.size()) - 1;
    mid.emplace(key, id);
    return id;
  };
  std::vector<std::array<int, 3>> F;
  for (int f = 0; f < m.num_faces(); ++f) {
    const int a = m.F(f, 0), b = m.F(f, 1), c = m.F(f, 2);
    const int ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
    F.push_back({a, ab, ca});
    F.push_back({ab, b, bc});
    F.push_back({ca, bc, c});
    F.push_back({ab, bc, ca});
  }
  return mesh_from(V, F);
}

// Longest-edge midpoint refinement up to `target_vertices`: same surface, more and smaller
// triangles (to reach a given size, e.g. 100k vertices, where 1-to-4 subdivision overshoots).
// Each pass splits, longest first, edges whose two faces no other split of the pass touches.
inline SurfaceMesh refine_to(const SurfaceMesh& m, int target_vertices) {
  auto edge_key = [](int a, int b) { return std::pair<int, int>(std::min(a, b), std::max(a, b)); };
  std::vector<Vec3> V;
  for (int i = 0; i < m.num_vertices(); ++i) V.push_back(m.V.row(i).transpose());
  std::vector<std::array<int, 3>> F;
  for (int f = 0; f < m.num_faces(); ++f) F.push_back({m.F(f, 0), m.F(f, 1), m.F(f, 2)});
  while (static_cast<int>(V.size()) < target_vertices) {
    std::map<std::pair<int, int>, std::vector<int>> faces_of_edge;
    for (int f = 0; f < static_cast<int>(F.size()); ++f)
      for (int k = 0; k < 3; ++k)
        faces_of_edge[edge_key(F[f][k], F[f][(k + 1) % 3])].push_back(f);
    std::vector<std::pair<double, std::pair<int, int>>> edges;
    for (const auto& [e, fs] : faces_of_edge)
      if (fs.size() == 2) edges.push_back({-(V[e.first] - V[e.second]).squaredNorm(), e});
    std::sort(edges.begin(), edges.end());
    std::vector<char> touched(F.size(), 0);
    int split = 0;
    for (const auto& [negative_length, e] : edges) {
      if (static_cast<int>(V.size()) >= target_vertices) break;
      const auto& fs = faces_of_edge[e];
      if (touched[fs[0]] || touched[fs[1]]) continue;
      V.push_back(0.5 * (V[e.first] + V[e.second]));
      const int mid = static_cast<int>(V.size()) - 1;
      for (const int f : fs) {
        touched[f] = 1;
        auto tri = F[f];
        int k = 0;  // position of the edge (tri[k], tri[k+1]) in the face, either direction
        while (edge_key(tri[k], tri[(k + 1) % 3]) != e) ++k;
        F[f] = {tri[k], mid, tri[(k + 2) % 3]};
        F.push_back({mid, tri[(k + 1) % 3], tri[(k + 2) % 3]});
        touched.push_back(1);
      }
      ++split;
    }
    if (split == 0) break;
  }
  return mesh_from(V, F);
}

// A benchmark case's mesh: the file at `path`, or with an "x4:" prefix that file subdivided
// once 1-to-4. False, with `name` and the reason on stderr, if it cannot be read.
inline bool load_case(const std::string& name, const std::string& path, SurfaceMesh& mesh) {
  try {
    mesh = path.rfind("x4:", 0) == 0 ? subdivide(read_mesh(path.substr(3))) : read_mesh(path);
    return true;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
    return false;
  }
}

// If argv[i] is `flag` and a number follows, reads it (at least 1) into `value`, moves i past
// it and returns true.
inline bool count_option(const char* flag, int argc, char** argv, int& i, int& value) {
  if (std::string(argv[i]) != flag || i + 1 >= argc) return false;
  value = std::max(1, std::atoi(argv[++i]));
  return true;
}

// The meshes a bench was given, or else `defaults`: names under `shared`/meshes/cgal, an
// "x4:" in front kept (subdivided once, load_case).
inline std::vector<std::string> meshes_or(std::vector<std::string> given, const std::string& shared,
                                          const std::vector<std::string>& defaults) {
  if (!given.empty()) return given;
  for (const std::string& d : defaults) {
    const bool x4 = d.rfind("x4:", 0) == 0;
    given.push_back((x4 ? "x4:" : "") + shared + "/meshes/cgal/" + d.substr(x4 ? 3 : 0));
  }
  return given;
}

}  // namespace skelsym::bench
