#pragma once
// Helpers shared by the benchmark programs.

#include <algorithm>
#include <array>
#include <map>
#include <utility>
#include <vector>

#include "skelsym/core/surface_mesh.h"

namespace skelsym::bench {

/// Median of the values (0 for none).
inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

// 1-to-4 midpoint subdivision: same surface, 4x the faces (to reach ~100k vertices).
inline SurfaceMesh subdivide(const SurfaceMesh& m) {
  SurfaceMesh out;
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
  out.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i) out.V.row(static_cast<Eigen::Index>(i)) = V[i].transpose();
  out.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t f = 0; f < F.size(); ++f)
    for (int k = 0; k < 3; ++k) out.F(static_cast<Eigen::Index>(f), k) = F[f][static_cast<std::size_t>(k)];
  return out;
}

}  // namespace skelsym::bench
