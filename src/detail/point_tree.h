#pragma once
// A nanoflann k-d tree over the rows of a #P by 3 matrix (or a subset of them), for the
// library's nearest-neighbour queries. Private: nanoflann stays out of the public headers.

#include <array>
#include <cstddef>
#include <memory>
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
    tree_ = std::make_unique<Tree>(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    tree_->buildIndex();
  }
  // The tree refers to cloud_: not movable.
  PointTree(const PointTree&) = delete;
  PointTree& operator=(const PointTree&) = delete;

  [[nodiscard]] std::size_t size() const { return cloud_.ids.size(); }

  /// Up to k nearest indexed rows of P to q, nearest first (row ids of P).
  void knn(const Vec3& q, std::size_t k, std::vector<int>& rows, std::vector<double>& sq_dist) const {
    k = std::min(k, size());
    // Small k (every caller so far) needs no heap buffer for the tree's indices.
    std::array<std::size_t, 32> small{};
    std::vector<std::size_t> large(k > small.size() ? k : 0);
    std::size_t* idx = k > small.size() ? large.data() : small.data();
    sq_dist.resize(k);
    const double p[3] = {q.x(), q.y(), q.z()};
    k = tree_->knnSearch(p, k, idx, sq_dist.data());
    rows.resize(k);
    sq_dist.resize(k);
    for (std::size_t i = 0; i < k; ++i) rows[i] = cloud_.ids[idx[i]];
  }

  /// The nearest indexed row of P to q (-1 for an empty tree). The same search as knn(q, 1),
  /// without its three allocations: the reflection stage asks this ~10^5 times per shape.
  [[nodiscard]] int nearest(const Vec3& q) const {
    if (size() == 0) return -1;
    std::size_t idx = 0;
    double sq_dist = 0;
    nanoflann::KNNResultSet<double, std::size_t> result(1);
    result.init(&idx, &sq_dist);
    const double p[3] = {q.x(), q.y(), q.z()};
    tree_->findNeighbors(result, p, nanoflann::SearchParams());
    return result.size() == 0 ? -1 : cloud_.ids[idx];
  }

 private:
  // The indexed rows copied side by side (x, y, z of row ids[i] at 3i): the search reads them
  // without going through ids and P (7% faster queries on camel; the same tree and answers).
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
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3, std::size_t>;
  Cloud cloud_;
  std::unique_ptr<Tree> tree_;
};

}  // namespace skelsym::detail
