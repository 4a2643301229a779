#include "skelsym/symmetrize/skinning.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "skelsym/core/exceptions.h"
#include "../detail/parallel.h"
#include "../detail/point_tree.h"

namespace skelsym {
namespace {

// Row-normalizes, drops tiny entries and renormalizes.
Eigen::SparseMatrix<double, Eigen::RowMajor> normalized(const Eigen::SparseMatrix<double, Eigen::RowMajor>& W,
                                                        double min_weight) {
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<std::size_t>(W.nonZeros()));
  for (int i = 0; i < W.outerSize(); ++i) {
    double sum = 0;
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(W, i); it; ++it) sum += it.value();
    if (sum <= 0) continue;
    double kept = 0;
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(W, i); it; ++it)
      if (it.value() / sum >= min_weight) kept += it.value();
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(W, i); it; ++it)
      if (it.value() / sum >= min_weight) t.emplace_back(i, static_cast<int>(it.col()), it.value() / kept);
  }
  Eigen::SparseMatrix<double, Eigen::RowMajor> out(W.rows(), W.cols());
  out.setFromTriplets(t.begin(), t.end());
  return out;
}

}  // namespace

std::vector<int> vertex_nodes(const SkeletonGraph& skeleton, const MatX3d& V) {
  const int nv = static_cast<int>(V.rows());
  std::vector<int> node(nv, -1);
  if (skeleton.has_samples())
    for (int n = 0; n < skeleton.num_nodes(); ++n)
      for (const int v : skeleton.samples[n])
        if (v >= 0 && v < nv) node[v] = n;
  if (std::find(node.begin(), node.end(), -1) == node.end()) return node;
  if (skeleton.num_nodes() == 0) throw InvalidInput("skinning: the skeleton has no nodes");
  const detail::PointTree tree(skeleton.positions);
  for (int v = 0; v < nv; ++v)
    if (node[v] < 0) node[v] = tree.nearest(V.row(v).transpose());
  return node;
}

BoneWeights bone_weights(const MatX3d& V, const MatX3i& F, const SkeletonGraph& skeleton, const BoneSet& bones,
                         const SkinningOptions& opt) {
  const int nv = static_cast<int>(V.rows());
  const int nb = static_cast<int>(bones.bones.size());
  if (nb == 0) throw InvalidInput("skinning: the skeleton has no bones");
  if (static_cast<int>(bones.node_bones.size()) != skeleton.num_nodes())
    throw InvalidInput("skinning: bones do not belong to this skeleton");
  BoneWeights out;
  out.vertex_node = vertex_nodes(skeleton, V);

  // Candidate bones per node: its own bones and the bones sharing an end with them.
  std::vector<std::vector<int>> candidates(skeleton.num_nodes());
  for (int n = 0; n < skeleton.num_nodes(); ++n) {
    std::vector<int>& c = candidates[n];
    for (const int b : bones.node_bones[n]) {
      c.push_back(b);
      for (const int end : {bones.bones[b].from, bones.bones[b].to})
        for (const int b2 : bones.node_bones[end]) c.push_back(b2);
    }
    std::sort(c.begin(), c.end());
    c.erase(std::unique(c.begin(), c.end()), c.end());
  }

  // Each vertex's raw weights into its own slots (vertices in parallel), then the triplets in
  // vertex order, as a sequential loop would list them.
  std::vector<std::size_t> first(static_cast<std::size_t>(nv) + 1, 0);
  for (int v = 0; v < nv; ++v) {
    const std::size_t n = candidates[out.vertex_node[v]].size();
    if (n == 0) throw InvalidInput("skinning: a vertex's skeleton node lies on no bone");
    first[static_cast<std::size_t>(v) + 1] = first[static_cast<std::size_t>(v)] + n;
  }
  std::vector<double> raw(first.back());
  auto raw_weights = [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v) {
      const std::vector<int>& c = candidates[out.vertex_node[v]];
      const Vec3 x = V.row(static_cast<long>(v)).transpose();
      double* d = raw.data() + first[v];
      double dmin = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < c.size(); ++k) {
        d[k] = closest_on_bone(skeleton, bones.bones[c[k]], x).distance;
        dmin = std::min(dmin, d[k]);
      }
      const double eps = 1e-12 + 1e-6 * dmin;
      for (std::size_t k = 0; k < c.size(); ++k)
        d[k] = std::pow((dmin + eps) / (d[k] + eps), opt.falloff);
    }
  };
  detail::parallel_chunks(static_cast<std::size_t>(nv), 2048, opt.threads, raw_weights);
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(raw.size());
  for (int v = 0; v < nv; ++v) {
    const std::vector<int>& c = candidates[out.vertex_node[v]];
    for (std::size_t k = 0; k < c.size(); ++k)
      t.emplace_back(v, c[k], raw[first[static_cast<std::size_t>(v)] + k]);
  }
  Eigen::SparseMatrix<double, Eigen::RowMajor> W(nv, nb);
  W.setFromTriplets(t.begin(), t.end());
  W = normalized(W, 0.0);

  if (opt.smoothing_rounds > 0 && F.rows() > 0) {
    // S = row-normalized (I + adjacency).
    std::vector<Eigen::Triplet<double>> a;
    a.reserve(static_cast<std::size_t>(F.rows()) * 6 + static_cast<std::size_t>(nv));
    for (int v = 0; v < nv; ++v) a.emplace_back(v, v, 1.0);
    for (int f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k) a.emplace_back(F(f, k), F(f, (k + 1) % 3), 1.0);
    Eigen::SparseMatrix<double, Eigen::RowMajor> S(nv, nv);
    S.setFromTriplets(a.begin(), a.end(), [](double, double b) { return b; });  // edges once
    S = normalized(S, 0.0);
    for (int r = 0; r < opt.smoothing_rounds; ++r) W = (S * W).pruned();
  }
  out.W = normalized(W, opt.min_weight);
  out.heaviest.assign(nv, 0);
  out.rigidity = Eigen::VectorXd::Zero(nv);
  for (int v = 0; v < nv; ++v)
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(out.W, v); it; ++it)
      if (it.value() > out.rigidity[v]) out.rigidity[v] = it.value(), out.heaviest[v] = static_cast<int>(it.col());
  return out;
}

BoneTransform stretch_bone(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1, double s) {
  BoneTransform T;
  T.origin = p0;
  T.new_origin = q0;
  const double l0 = (p1 - p0).norm(), l1 = (q1 - q0).norm();
  if (l0 <= 0 || l1 <= 0) {
    T.M = s * Eigen::Matrix3d::Identity();
    return T;
  }
  const Vec3 d0 = (p1 - p0) / l0, d1 = (q1 - q0) / l1;
  const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(d0, d1).toRotationMatrix();
  const Eigen::Matrix3d P = d0 * d0.transpose();
  T.M = R * ((l1 / l0) * P + s * (Eigen::Matrix3d::Identity() - P));
  return T;
}

MatX3d blend(const MatX3d& V, const BoneWeights& weights, const std::vector<BoneTransform>& transforms) {
  if (weights.W.rows() != V.rows() || weights.W.cols() != static_cast<long>(transforms.size()))
    throw InvalidInput("blend: weights, vertices and transforms disagree in size");
  MatX3d out(V.rows(), 3);
  for (int v = 0; v < V.rows(); ++v) {
    const Vec3 x = V.row(v).transpose();
    Vec3 y = Vec3::Zero();
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(weights.W, v); it; ++it)
      y += it.value() * transforms[it.col()].apply(x);
    out.row(v) = y.transpose();
  }
  return out;
}

}  // namespace skelsym
