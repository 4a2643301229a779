#include "skelsym/symmetrize/skinning.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include <Eigen/Geometry>

#include "skelsym/core/exceptions.h"
#include "../detail/parallel.h"
#include "../detail/point_tree.h"

namespace skelsym {
namespace {

// Row-normalizes, drops tiny entries and renormalizes (rows that sum to 0 or less become
// empty). Built in place of the rows, without triplets to sort: the rows stay in order.
Eigen::SparseMatrix<double, Eigen::RowMajor> normalized(const Eigen::SparseMatrix<double, Eigen::RowMajor>& W,
                                                        double min_weight) {
  using Row = Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator;
  std::vector<int> cols;
  std::vector<double> vals;
  cols.reserve(static_cast<std::size_t>(W.nonZeros())),
      vals.reserve(static_cast<std::size_t>(W.nonZeros()));
  std::vector<int> first(static_cast<std::size_t>(W.outerSize()) + 1, 0);
  for (int i = 0; i < W.outerSize(); ++i) {
    double sum = 0;
    for (Row it(W, i); it; ++it) sum += it.value();
    if (sum > 0) {
      double kept = 0;
      for (Row it(W, i); it; ++it)
        if (it.value() / sum >= min_weight) kept += it.value();
      for (Row it(W, i); it; ++it)
        if (it.value() / sum >= min_weight)
          cols.push_back(static_cast<int>(it.col())), vals.push_back(it.value() / kept);
    }
    first[static_cast<std::size_t>(i) + 1] = static_cast<int>(cols.size());
  }
  Eigen::SparseMatrix<double, Eigen::RowMajor> out(W.rows(), W.cols());
  out.resizeNonZeros(static_cast<Eigen::Index>(cols.size()));
  std::copy(first.begin(), first.end(), out.outerIndexPtr());
  std::copy(cols.begin(), cols.end(), out.innerIndexPtr());
  std::copy(vals.begin(), vals.end(), out.valuePtr());
  return out;
}

// The rows of S = row-normalized (I + A), A the face graph's directed edges (each face edge
// (F(f, k), F(f, k + 1)) once): per vertex, itself and the vertices it has an edge to,
// ascending, each with weight 1 / (their count).
struct SmoothingRows {
  std::vector<std::size_t> first;  // #V + 1
  std::vector<int> col;
};

SmoothingRows smoothing_rows(int nv, const MatX3i& F) {
  SmoothingRows S;
  S.first.assign(static_cast<std::size_t>(nv) + 1, 0);
  for (int v = 0; v < nv; ++v) ++S.first[static_cast<std::size_t>(v) + 1];
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ++S.first[static_cast<std::size_t>(F(f, k)) + 1];
  for (int v = 0; v < nv; ++v)
    S.first[static_cast<std::size_t>(v) + 1] += S.first[static_cast<std::size_t>(v)];
  std::vector<std::size_t> at(S.first.begin(), S.first.end() - 1);
  S.col.resize(S.first.back());
  for (int v = 0; v < nv; ++v) S.col[at[static_cast<std::size_t>(v)]++] = v;
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) S.col[at[static_cast<std::size_t>(F(f, k))]++] = F(f, (k + 1) % 3);
  // Sorted and unique per row, then packed.
  std::size_t out = 0;
  std::size_t begin = 0;
  for (int v = 0; v < nv; ++v) {
    const std::size_t end = S.first[static_cast<std::size_t>(v) + 1];
    std::sort(S.col.begin() + static_cast<long>(begin), S.col.begin() + static_cast<long>(end));
    const auto last = std::unique(S.col.begin() + static_cast<long>(begin),
                                  S.col.begin() + static_cast<long>(end));
    const std::size_t kept =
        static_cast<std::size_t>(last - (S.col.begin() + static_cast<long>(begin)));
    std::copy(S.col.begin() + static_cast<long>(begin), last,
              S.col.begin() + static_cast<long>(out));
    S.first[static_cast<std::size_t>(v)] = out;
    out += kept;
    begin = end;
  }
  S.first[static_cast<std::size_t>(nv)] = out;
  S.col.resize(out);
  return S;
}

// One smoothing round W ← S·W, row by row on several threads. Each row's entries are summed in
// the order Eigen's sparse product uses (the rows of W in S's column order, each row's columns
// ascending), so the values are the product's, bit for bit; the product ran on one thread and
// took 124 ms of the 158 ms of skinning weights at 100k vertices. The weights are positive, so
// no entry cancels to zero (the product's pruned() removed none).
Eigen::SparseMatrix<double, Eigen::RowMajor> smoothed(
    const SmoothingRows& S, const Eigen::SparseMatrix<double, Eigen::RowMajor>& W, int threads) {
  const int nv = static_cast<int>(W.rows());
  const int nb = static_cast<int>(W.cols());
  const int* wp = W.outerIndexPtr();
  const int* wi = W.innerIndexPtr();
  const double* wx = W.valuePtr();
  // Row v's terms s · W(u, j) for u in S's row v (ascending), j in W's row u (ascending):
  // `touched` gets the columns met, in the order met, and with `values` their sums go into
  // `acc`. `seen` is all zero on entry and on return.
  auto merge_row = [&](auto values, std::size_t v, std::vector<double>& acc, std::vector<char>& seen,
                       std::vector<int>& touched) {
    const std::size_t k0 = S.first[v], k1 = S.first[v + 1];
    const double s = 1.0 / static_cast<double>(k1 - k0);
    touched.clear();
    for (std::size_t k = k0; k < k1; ++k)
      for (int e = wp[S.col[k]]; e < wp[S.col[k] + 1]; ++e) {
        const auto j = static_cast<std::size_t>(wi[e]);
        if (!seen[j]) {
          seen[j] = 1;
          if constexpr (decltype(values)::value) acc[j] = s * wx[e];
          touched.push_back(wi[e]);
        } else if constexpr (decltype(values)::value) {
          acc[j] += s * wx[e];
        }
      }
    for (const int j : touched) seen[static_cast<std::size_t>(j)] = 0;
  };
  // Each row merged twice, for its size and then for its values in place: a buffer sized for
  // the terms (not the sums) held up to 40 MB per round at 100k vertices, zeroed and paged in.
  auto each_row = [&](auto values, auto&& use) {
    detail::parallel_chunks(static_cast<std::size_t>(nv), 2048, threads, [&](std::size_t begin, std::size_t end) {
      std::vector<double> acc(static_cast<std::size_t>(nb), 0.0);
      std::vector<char> seen(static_cast<std::size_t>(nb), 0);
      std::vector<int> touched;
      for (std::size_t v = begin; v < end; ++v) {
        merge_row(values, v, acc, seen, touched);
        use(v, acc, touched);
      }
    });
  };
  std::vector<int> count(static_cast<std::size_t>(nv), 0);
  each_row(std::false_type{}, [&](std::size_t v, const std::vector<double>&, const std::vector<int>& cols) {
    count[v] = static_cast<int>(cols.size());
  });
  Eigen::SparseMatrix<double, Eigen::RowMajor> out(nv, nb);
  std::size_t total = 0;
  for (const int n : count) total += static_cast<std::size_t>(n);
  out.resizeNonZeros(static_cast<Eigen::Index>(total));
  int* op = out.outerIndexPtr();
  op[0] = 0;
  for (int v = 0; v < nv; ++v) op[v + 1] = op[v] + count[static_cast<std::size_t>(v)];
  int* oi = out.innerIndexPtr();
  double* ox = out.valuePtr();
  each_row(std::true_type{}, [&](std::size_t v, const std::vector<double>& acc, std::vector<int>& cols) {
    std::sort(cols.begin(), cols.end());  // a row's columns ascending
    int at = op[v];
    for (const int j : cols) oi[at] = j, ox[at] = acc[static_cast<std::size_t>(j)], ++at;
  });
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
    const SmoothingRows S = smoothing_rows(nv, F);
    for (int r = 0; r < opt.smoothing_rounds; ++r) W = smoothed(S, W, opt.threads);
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
