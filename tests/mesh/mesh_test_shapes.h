#pragma once
// Small meshes built in code for the mesh-module tests: known topology, no files.

#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "skelsym/core/surface_mesh.h"

namespace skelsym::test {

inline SurfaceMesh make_mesh(const std::vector<Vec3>& v, const std::vector<std::array<int, 3>>& f) {
  SurfaceMesh m;
  m.V.resize(static_cast<int>(v.size()), 3);
  for (int i = 0; i < static_cast<int>(v.size()); ++i) m.V.row(i) = v[i].transpose();
  m.F.resize(static_cast<int>(f.size()), 3);
  for (int i = 0; i < static_cast<int>(f.size()); ++i) m.F.row(i) << f[i][0], f[i][1], f[i][2];
  return m;
}

/// Outward-oriented regular tetrahedron.
inline SurfaceMesh tetrahedron() {
  return make_mesh({{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}},
                   {{{0, 1, 2}}, {{0, 3, 1}}, {{0, 2, 3}}, {{1, 3, 2}}});
}

/// Unit icosphere subdivided `levels` times (level 2: 162 vertices, 320 faces), outward.
inline SurfaceMesh icosphere(int levels, const Vec3& center = Vec3::Zero(), double r = 1.0) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<int, 3>> f = {
      {{0, 11, 5}}, {{0, 5, 1}},  {{0, 1, 7}},   {{0, 7, 10}}, {{0, 10, 11}},
      {{1, 5, 9}},  {{5, 11, 4}}, {{11, 10, 2}}, {{10, 7, 6}}, {{7, 1, 8}},
      {{3, 9, 4}},  {{3, 4, 2}},  {{3, 2, 6}},   {{3, 6, 8}},  {{3, 8, 9}},
      {{4, 9, 5}},  {{2, 4, 11}}, {{6, 2, 10}},  {{8, 6, 7}},  {{9, 8, 1}}};
  for (auto& p : v) p.normalize();
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      const int id = static_cast<int>(v.size()) - 1;
      mid.emplace(key, id);
      return id;
    };
    std::vector<std::array<int, 3>> g;
    for (const auto& t3 : f) {
      const int a = midpoint(t3[0], t3[1]), b = midpoint(t3[1], t3[2]), c = midpoint(t3[2], t3[0]);
      g.push_back({{t3[0], a, c}});
      g.push_back({{t3[1], b, a}});
      g.push_back({{t3[2], c, b}});
      g.push_back({{a, b, c}});
    }
    f = g;
  }
  for (auto& p : v) p = center + r * p;
  return make_mesh(v, f);
}

/// Torus as an n by m grid (genus 1), outward.
inline SurfaceMesh torus(int n, int m, double R = 2.0, double r = 0.7) {
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> f;
  const double pi = std::acos(-1.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double u = 2 * pi * i / n, w = 2 * pi * j / m;
      v.emplace_back((R + r * std::cos(w)) * std::cos(u), (R + r * std::cos(w)) * std::sin(u),
                     r * std::sin(w));
    }
  auto id = [&](int i, int j) { return (i % n) * m + (j % m); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      f.push_back({{id(i, j), id(i + 1, j), id(i + 1, j + 1)}});
      f.push_back({{id(i, j), id(i + 1, j + 1), id(i, j + 1)}});
    }
  return make_mesh(v, f);
}

/// `a` followed by `b` (b's indices shifted).
inline SurfaceMesh concatenate(const SurfaceMesh& a, const SurfaceMesh& b) {
  SurfaceMesh m;
  m.V.resize(a.V.rows() + b.V.rows(), 3);
  m.V << a.V, b.V;
  m.F.resize(a.F.rows() + b.F.rows(), 3);
  m.F << a.F, (b.F.array() + a.num_vertices()).matrix();
  return m;
}

/// `m` without the faces for which `drop(face)` is true (vertices kept).
template <class Pred>
SurfaceMesh drop_faces(const SurfaceMesh& m, Pred drop) {
  SurfaceMesh out = m;
  std::vector<int> keep;
  for (int f = 0; f < m.num_faces(); ++f)
    if (!drop(f)) keep.push_back(f);
  out.F.resize(static_cast<int>(keep.size()), 3);
  for (int i = 0; i < static_cast<int>(keep.size()); ++i) out.F.row(i) = m.F.row(keep[i]);
  return out;
}

}  // namespace skelsym::test
