// Mesh helpers shared by the symmetrization steps: vertex areas and adjacency, and local
// untangling of faces a deformation turned over.
#include "detail/untangle.h"

#include <algorithm>

#include <Eigen/Geometry>

namespace skelsym::detail {

// One third of the area of the faces around each vertex.
Eigen::VectorXd vertex_areas(const MatX3d& V, const MatX3i& F) {
  Eigen::VectorXd a = Eigen::VectorXd::Zero(V.rows());
  for (int f = 0; f < F.rows(); ++f) {
    const Vec3 p = V.row(F(f, 0)).transpose(), q = V.row(F(f, 1)).transpose(), r = V.row(F(f, 2)).transpose();
    const double area = 0.5 * (q - p).cross(r - p).norm();
    for (int k = 0; k < 3; ++k) a[F(f, k)] += area / 3.0;
  }
  return a;
}

std::vector<std::vector<int>> vertex_adjacency(int nv, const MatX3i& F) {
  std::vector<std::vector<int>> adj(nv);
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) adj[F(f, k)].push_back(F(f, (k + 1) % 3)), adj[F(f, (k + 1) % 3)].push_back(F(f, k));
  for (auto& a : adj) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }
  return adj;
}

// Faces whose normal turned by more than 90° from the input (slivers of the input excluded).
std::vector<int> flipped_faces(const MatX3d& V0, const MatX3d& V, const MatX3i& F, double min_area) {
  std::vector<int> out;
  for (int f = 0; f < F.rows(); ++f) {
    auto normal = [&](const MatX3d& X) {
      const Vec3 a = X.row(F(f, 0)).transpose(), b = X.row(F(f, 1)).transpose(), c = X.row(F(f, 2)).transpose();
      return Vec3((b - a).cross(c - a));
    };
    const Vec3 n0 = normal(V0);
    if (0.5 * n0.norm() < min_area) continue;
    if (n0.dot(normal(V)) <= 0) out.push_back(f);
  }
  return out;
}

// Local untangling: the vertices of flipped faces and their neighbours move to the average of
// their neighbours, a few rounds, until no face is flipped. Folds appear where blended bone
// transforms meet (armpits, crotch); the smoothing is confined to them.
int untangle(const MatX3d& V0, MatX3d& V, const MatX3i& F, const std::vector<std::vector<int>>& vadj, int rounds,
             const MatX3d* fallback, bool restore_reference) {
  // Only faces too small for a reliable normal are left out: at 1e-3 of the mean area, small
  // but well-shaped input faces (KIDS 0001: 1.2e-4 of the mean, smallest angle > 0.1°) were
  // left flipped, and they are flipped faces all the same.
  const double min_area = 1e-8 * vertex_areas(V0, F).sum() / std::max<long>(1, F.rows());
  std::vector<int> flipped = flipped_faces(V0, V, F, min_area);
  const int initial = static_cast<int>(flipped.size());
  for (int r = 0; r < rounds && !flipped.empty(); ++r) {
    std::vector<char> mark(V.rows(), 0);
    for (const int f : flipped)
      for (int k = 0; k < 3; ++k) {
        mark[F(f, k)] = 1;
        for (const int w : vadj[F(f, k)]) mark[w] = 1;
      }
    const MatX3d before = V;
    for (int v = 0; v < V.rows(); ++v) {
      if (!mark[v] || vadj[v].empty()) continue;
      Vec3 avg = Vec3::Zero();
      for (const int w : vadj[v]) avg += before.row(w).transpose();
      V.row(v) = (avg / static_cast<double>(vadj[v].size())).transpose();
    }
    flipped = flipped_faces(V0, V, F, min_area);
  }
  // Folds the smoothing cannot open (the averaging's targets crossed over; CGAL man.off: 16
  // faces left after 10 rounds and after 100): blend towards the fallback's positions around
  // them, V = from + α (V − from) with α = 0 on every fold seen so far and rising to 1 over a
  // band of rings that widens each round; then, if asked, the same towards the reference
  // `V0` for folds the fallback has too (skinning folds at an armpit). A hard copy of a
  // growing region instead left a seam where the two shapes differ by several edge lengths,
  // and the seam folded on dense meshes (KIDS 0001, 60k vertices: 93 faces left after 10
  // rounds). Each phase keeps its best state. (Extrinsic straightening does not ask: going
  // back to the unstraightened pose around a fold undid the straightening there, TOSCA
  // david1 3.8 -> 6.2%.)
  auto restore = [&](const MatX3d& from) {
    if (from.rows() != V.rows() || flipped.empty()) return;
    const MatX3d start = V;
    MatX3d best = V;
    std::vector<int> best_flipped = flipped;
    std::vector<char> seed(V.rows(), 0);
    for (int r = 0; r < rounds && !flipped.empty(); ++r) {
      for (const int f : flipped)
        for (int k = 0; k < 3; ++k) seed[F(f, k)] = 1;
      // Ring distance from the folds, up to the band's width.
      const int width = 2 * (r + 1);
      std::vector<int> ring(V.rows(), width), frontier;
      for (int v = 0; v < V.rows(); ++v)
        if (seed[v]) ring[v] = 0, frontier.push_back(v);
      for (int d = 1; d < width && !frontier.empty(); ++d) {
        std::vector<int> next;
        for (const int v : frontier)
          for (const int w : vadj[v])
            if (ring[w] > d) ring[w] = d, next.push_back(w);
        frontier.swap(next);
      }
      for (int v = 0; v < V.rows(); ++v) {
        if (ring[v] >= width) {  // outside the band: exactly as before the phase
          V.row(v) = start.row(v);
          continue;
        }
        const double alpha = static_cast<double>(ring[v]) / width;
        V.row(v) = from.row(v) + alpha * (start.row(v) - from.row(v));
      }
      flipped = flipped_faces(V0, V, F, min_area);
      if (flipped.size() < best_flipped.size()) best = V, best_flipped = flipped;
    }
    V = best;
    flipped = best_flipped;
  };
  if (fallback != nullptr) restore(*fallback);
  if (restore_reference) restore(V0);
  return initial;
}

}  // namespace skelsym::detail
