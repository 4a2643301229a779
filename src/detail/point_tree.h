#pragma once
// A k-d tree over the rows of a #P by 3 matrix (or a subset of them), for the library's
// nearest-neighbour queries: its own for the nearest point, nanoflann's for k nearest.
// Private: nanoflann stays out of the public headers.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <mutex>
#include <vector>

#include <nanoflann.hpp>

#include "skelsym/core/types.h"

namespace skelsym::detail {

class PointTree {
 public:
  /// Indexes the rows `ids` of `P` (all rows when `ids` is empty); their coordinates are copied.
  explicit PointTree(const MatX3d& P, std::vector<int> ids = {}) : cloud_{{}, std::move(ids)} {
    if (cloud_.ids.empty()) {
      cloud_.ids.resize(static_cast<std::size_t>(P.rows()));
      for (std::size_t i = 0; i < cloud_.ids.size(); ++i) cloud_.ids[i] = static_cast<int>(i);
    }
    cloud_.xyz.resize(3 * cloud_.ids.size());
    for (std::size_t i = 0; i < cloud_.ids.size(); ++i)
      for (int d = 0; d < 3; ++d) cloud_.xyz[3 * i + d] = P(cloud_.ids[i], d);
    build_nearest_tree();
  }
  // nanoflann's tree refers to cloud_: not copyable.
  PointTree(const PointTree&) = delete;
  PointTree& operator=(const PointTree&) = delete;

  [[nodiscard]] std::size_t size() const { return cloud_.ids.size(); }

  /// Up to k nearest indexed rows of P to q, nearest first (row ids of P). Thread-safe.
  void knn(const Vec3& q, std::size_t k, std::vector<int>& rows, std::vector<double>& sq_dist) const {
    knn_within(q, k, std::numeric_limits<double>::infinity(), rows, sq_dist);
  }

  /// Up to k nearest indexed rows of P to q at a squared distance of at most `max_sq_dist`,
  /// nearest first: the first of `knn`'s answers that lie that close, the same rows in the
  /// same order. Subtrees beyond the bound are never entered, so a large k costs what the
  /// points within the bound cost (the reported map's wide rounds ask for up to 256 among
  /// sparse left-overs, and take only those within max_offset). Thread-safe.
  void knn_within(const Vec3& q, std::size_t k, double max_sq_dist, std::vector<int>& rows,
                  std::vector<double>& sq_dist) const {
    k = std::min(k, size());
    // nanoflann's tree, built on the first k-NN query: most trees only answer nearest().
    std::call_once(knn_built_, [this] {
      knn_tree_ =
          std::make_unique<KnnTree>(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(10));
      knn_tree_->buildIndex();
    });
    // Small k (every caller so far) needs no heap buffer for the tree's indices.
    std::array<std::size_t, 32> small{};
    std::vector<std::size_t> large(k > small.size() ? k : 0);
    std::size_t* idx = k > small.size() ? large.data() : small.data();
    sq_dist.resize(k);
    const double p[3] = {q.x(), q.y(), q.z()};
    if (k == 0) {
      rows.clear(), sq_dist.clear();
      return;
    }
    // nanoflann adds a point only when it lies strictly closer than the current worst, so
    // the bound is the next double above max_sq_dist (a point exactly at it counts).
    BoundedKnn found(k, std::nextafter(max_sq_dist, std::numeric_limits<double>::infinity()));
    found.init(idx, sq_dist.data());
    knn_tree_->findNeighbors(found, p, nanoflann::SearchParams());
    k = found.size();
    rows.resize(k);
    sq_dist.resize(k);
    for (std::size_t i = 0; i < k; ++i) rows[i] = cloud_.ids[idx[i]];
  }

  /// The nearest indexed row of P to q (-1 for an empty tree or a non-finite q). Among rows at
  /// exactly the same distance, any one.
  [[nodiscard]] int nearest(const Vec3& q) const {
    if (nodes_.empty()) return -1;
    const double p[3] = {q.x(), q.y(), q.z()};
    double offset[3] = {0, 0, 0};
    double best = std::numeric_limits<double>::infinity();
    int at = -1;
    search(0, p, offset, 0.0, best, at);
    return at < 0 ? -1 : cloud_.ids[static_cast<std::size_t>(at)];
  }

 private:
  // The reflection stage asks nearest() ~10^5 times per shape, a third of its time. This tree
  // answers in 0.112 us where nanoflann's took 0.127 (camel; man 0.141 / 0.169, 104k vertices
  // 0.176 / 0.223; skelsym-bench-point-tree, the same nearest distances) and builds in 1.2
  // instead of 1.5 ms: the points are stored in leaf order, so that a leaf is one contiguous
  // block, and the search is written for 3D.
  struct Node {
    double split = 0;  // inner node: the splitting coordinate
    int dim = -1;      // inner node: 0, 1 or 2; leaf: -1
    int a = 0, b = 0;  // inner node: left and right child; leaf: its points [a, b)
  };
  // Points per leaf at most; on camel (explore program) 8 were 11% slower, 16 the same.
  static constexpr int kLeafSize = 12;

  // Builds the nodes over the points as given, then puts the points in leaf order (nanoflann
  // indexes them in that order too, so they are stored once).
  void build_nearest_tree() {
    const int n = static_cast<int>(cloud_.ids.size());
    if (n == 0) return;
    std::vector<int> order(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) order[static_cast<std::size_t>(i)] = i;
    nodes_.reserve(static_cast<std::size_t>(4 * n / kLeafSize + 1));  // leaves hold ≥ 6
    build(order, 0, n);
    Cloud sorted{std::vector<double>(cloud_.xyz.size()), std::vector<int>(cloud_.ids.size())};
    for (std::size_t i = 0; i < order.size(); ++i) {
      const auto j = static_cast<std::size_t>(order[i]);
      for (std::size_t d = 0; d < 3; ++d) sorted.xyz[3 * i + d] = cloud_.xyz[3 * j + d];
      sorted.ids[i] = cloud_.ids[j];
    }
    cloud_ = std::move(sorted);
  }

  // Splits the points order[lo, hi) at the median of their widest coordinate.
  int build(std::vector<int>& order, int lo, int hi) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back({0.0, -1, lo, hi});
    if (hi - lo <= kLeafSize) return id;
    double low[3], high[3];
    for (int d = 0; d < 3; ++d) low[d] = std::numeric_limits<double>::infinity(), high[d] = -low[d];
    for (int i = lo; i < hi; ++i)
      for (int d = 0; d < 3; ++d) {
        const double x = coordinate(order[static_cast<std::size_t>(i)], d);
        low[d] = std::min(low[d], x), high[d] = std::max(high[d], x);
      }
    int dim = 0;
    for (int d = 1; d < 3; ++d)
      if (high[d] - low[d] > high[dim] - low[dim]) dim = d;
    const int mid = lo + (hi - lo) / 2;
    std::nth_element(order.begin() + lo, order.begin() + mid, order.begin() + hi,
                     [&](int u, int v) { return coordinate(u, dim) < coordinate(v, dim); });
    const double split = coordinate(order[static_cast<std::size_t>(mid)], dim);
    const int left = build(order, lo, mid);
    const int right = build(order, mid, hi);
    nodes_[static_cast<std::size_t>(id)] = {split, dim, left, right};
    return id;
  }
  [[nodiscard]] double coordinate(int i, int d) const {
    return cloud_.xyz[3 * static_cast<std::size_t>(i) + static_cast<std::size_t>(d)];
  }

  // Depth first, the query's side first. `offset` holds, per coordinate, the query's distance
  // to the region of `node` (0 where inside), and `reach` their squared sum: a region no
  // nearer than the best point so far is skipped (the incremental bound of Arya and Mount).
  void search(int node, const double* q, double* offset, double reach, double& best,
              int& at) const {
    const Node& nd = nodes_[static_cast<std::size_t>(node)];
    if (nd.dim < 0) {
      for (int i = nd.a; i < nd.b; ++i) {
        const double* x = &cloud_.xyz[3 * static_cast<std::size_t>(i)];
        const double dx = x[0] - q[0], dy = x[1] - q[1], dz = x[2] - q[2];
        const double d = dx * dx + dy * dy + dz * dz;
        if (d < best) best = d, at = i;
      }
      return;
    }
    const double diff = q[nd.dim] - nd.split;
    search(diff < 0 ? nd.a : nd.b, q, offset, reach, best, at);
    const double before = offset[nd.dim];
    const double far_reach = reach - before * before + diff * diff;
    if (far_reach < best) {
      offset[nd.dim] = diff;
      search(diff < 0 ? nd.b : nd.a, q, offset, far_reach, best, at);
      offset[nd.dim] = before;
    }
  }

  // nanoflann's result set for k nearest (its KNNResultSet's rule: kept sorted, a new point
  // inserted after those at the same distance), with the worst distance starting at a bound
  // instead of infinity. The slot of the k-th answer holds the bound until it is filled.
  class BoundedKnn {
   public:
    using DistanceType = double;
    using IndexType = std::size_t;
    using CountType = std::size_t;
    BoundedKnn(std::size_t capacity, double bound) : capacity_(capacity), bound_(bound) {}
    void init(std::size_t* indices, double* dists) {
      indices_ = indices, dists_ = dists, count_ = 0;
      dists_[capacity_ - 1] = bound_;
    }
    [[nodiscard]] std::size_t size() const { return count_; }
    [[nodiscard]] bool full() const { return count_ == capacity_; }
    [[nodiscard]] double worstDist() const { return dists_[capacity_ - 1]; }
    bool addPoint(double dist, std::size_t index) {
      std::size_t i = count_;
      for (; i > 0 && dists_[i - 1] > dist; --i)
        if (i < capacity_) dists_[i] = dists_[i - 1], indices_[i] = indices_[i - 1];
      if (i < capacity_) dists_[i] = dist, indices_[i] = index;
      if (count_ < capacity_) ++count_;
      return true;  // nanoflann's contract: false would end the search; a k-NN search needs all
    }

   private:
    std::size_t capacity_, count_ = 0;
    double bound_;
    std::size_t* indices_ = nullptr;
    double* dists_ = nullptr;
  };

  // The indexed rows (ids) and their coordinates side by side (x, y, z of ids[i] at 3i), in
  // leaf order once built; also nanoflann's dataset.
  struct Cloud {
    std::vector<double> xyz;
    std::vector<int> ids;
    [[nodiscard]] std::size_t kdtree_get_point_count() const { return ids.size(); }
    [[nodiscard]] double kdtree_get_pt(std::size_t i, std::size_t d) const {
      return xyz[3 * i + d];
    }
    template <class B>
    bool kdtree_get_bbox(B&) const { return false; }
  };
  using KnnTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>,
                                                      Cloud, 3, std::size_t>;
  Cloud cloud_;
  std::vector<Node> nodes_;
  mutable std::once_flag knn_built_;
  mutable std::unique_ptr<KnnTree> knn_tree_;
};

}  // namespace skelsym::detail
