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

namespace {

// Whether face f's normal turned by more than 90° from the input (a sliver of the input never).
bool face_flipped(const MatX3d& V0, const MatX3d& V, const MatX3i& F, int f, double min_area) {
  auto normal = [&](const MatX3d& X) {
    const Vec3 a = X.row(F(f, 0)).transpose(), b = X.row(F(f, 1)).transpose(),
               c = X.row(F(f, 2)).transpose();
    return Vec3((b - a).cross(c - a));
  };
  const Vec3 n0 = normal(V0);
  if (0.5 * n0.norm() < min_area) return false;
  return n0.dot(normal(V)) <= 0;
}

// flipped_faces() kept up to date while vertices move: only the faces around the vertices that
// moved are tested again. Testing every face after every round was most of the untangling's
// time on large meshes (0.07 s of man ×4's 140k faces, 30 full passes).
class FlipTracker {
 public:
  FlipTracker(const MatX3d& V0, const MatX3i& F, double min_area, const std::vector<int>& flipped)
      : V0_(V0), F_(F), min_area_(min_area), start_(static_cast<std::size_t>(V0.rows()) + 1, 0) {
    for (int f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k) ++start_[static_cast<std::size_t>(F(f, k)) + 1];
    for (std::size_t v = 0; v + 1 < start_.size(); ++v) start_[v + 1] += start_[v];
    faces_.resize(static_cast<std::size_t>(start_.back()));
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (int f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k)
        faces_[static_cast<std::size_t>(fill[static_cast<std::size_t>(F(f, k))]++)] = f;
    set(flipped);
  }

  // The flipped faces are exactly `flipped` (a state seen before).
  void set(const std::vector<int>& flipped) {
    status_.assign(static_cast<std::size_t>(F_.rows()), 0);
    for (const int f : flipped) status_[static_cast<std::size_t>(f)] = 1;
  }

  // The vertices marked in `moved` have moved to V; returns the flipped faces, ascending.
  std::vector<int> update(const MatX3d& V, const std::vector<char>& moved) {
    for (std::size_t v = 0; v < moved.size(); ++v)
      if (moved[v])
        for (int a = start_[v]; a < start_[v + 1]; ++a) {
          const int f = faces_[static_cast<std::size_t>(a)];
          status_[static_cast<std::size_t>(f)] = face_flipped(V0_, V, F_, f, min_area_) ? 1 : 0;
        }
    std::vector<int> out;
    for (std::size_t f = 0; f < status_.size(); ++f)
      if (status_[f]) out.push_back(static_cast<int>(f));
    return out;
  }

 private:
  const MatX3d& V0_;
  const MatX3i& F_;
  double min_area_;
  std::vector<int> start_, faces_;  // vertex v's faces: faces_[start_[v] .. start_[v + 1])
  std::vector<char> status_;
};

}  // namespace

// Faces whose normal turned by more than 90° from the input (slivers of the input excluded).
std::vector<int> flipped_faces(const MatX3d& V0, const MatX3d& V, const MatX3i& F, double min_area) {
  std::vector<int> out;
  for (int f = 0; f < F.rows(); ++f)
    if (face_flipped(V0, V, F, f, min_area)) out.push_back(f);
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
  if (flipped.empty()) return initial;
  FlipTracker tracker(V0, F, min_area, flipped);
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
    flipped = tracker.update(V, mark);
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
      // The band only widens (seeds accumulate, the width grows), so a vertex outside it has
      // been outside every earlier band and is still at `start`: only the band moves.
      std::vector<char> moved(V.rows(), 0);
      for (int v = 0; v < V.rows(); ++v) {
        if (ring[v] >= width) {  // outside the band: exactly as before the phase
          V.row(v) = start.row(v);
          continue;
        }
        const double alpha = static_cast<double>(ring[v]) / width;
        V.row(v) = from.row(v) + alpha * (start.row(v) - from.row(v));
        moved[v] = 1;
      }
      flipped = tracker.update(V, moved);
      if (flipped.size() < best_flipped.size()) best = V, best_flipped = flipped;
    }
    V = best;
    flipped = best_flipped;
    tracker.set(flipped);
  };
  if (fallback != nullptr) restore(*fallback);
  if (restore_reference) restore(V0);
  return initial;
}

}  // namespace skelsym::detail
