#include "../detail/triangle_bvh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <Eigen/Geometry>

namespace skelsym::detail {
namespace {

constexpr int kLeafSize = 4;
constexpr int kSahDepth = 48;  // then at most log2(2^31 / 4) median levels: depth < 80
constexpr double kInf = std::numeric_limits<double>::infinity();

// The faces the tree indexes: no plane, no hit (CGAL's tree leaves such faces out too); nor
// from a face with a non-finite corner, which would also poison the boxes above it.
bool indexable(const Vec3& p, const Vec3& q, const Vec3& r) {
  return (q - p).cross(r - p).squaredNorm() > 0.0 && (p + q + r).allFinite();
}

}  // namespace

TriangleBvh::TriangleBvh(const MatX3d& V, const MatX3i& F) {
  std::vector<int> order;
  Extents ext;
  ext.centroid.resize(static_cast<std::size_t>(F.rows()));
  ext.lo.resize(static_cast<std::size_t>(F.rows())),
      ext.hi.resize(static_cast<std::size_t>(F.rows()));
  for (int f = 0; f < F.rows(); ++f) {
    const Vec3 p = V.row(F(f, 0)).transpose(), q = V.row(F(f, 1)).transpose(),
               r = V.row(F(f, 2)).transpose();
    if (!indexable(p, q, r)) continue;
    const auto i = static_cast<std::size_t>(f);
    ext.centroid[i] = (p + q + r) / 3.0;
    ext.lo[i] = p.cwiseMin(q).cwiseMin(r), ext.hi[i] = p.cwiseMax(q).cwiseMax(r);
    order.push_back(f);
  }
  tri_.reserve(order.size()), tri_face_.reserve(order.size());
  nodes_.reserve(2 * order.size() / kLeafSize + 1);
  if (order.empty()) return;
  build(V, F, ext, order, 0, static_cast<int>(order.size()), 0);
}

// Rounded outwards to single precision, and padded by a hair of the box's size and position
// besides: a slab test rounded the wrong way must not cull a triangle touching its box.
void TriangleBvh::set_box(Node& node, const Vec3& lo, const Vec3& hi) {
  for (int k = 0; k < 3; ++k) {
    const double pad =
        1e-6 * (hi[k] - lo[k]) + 1e-7 * std::max(std::abs(lo[k]), std::abs(hi[k])) + 1e-30;
    node.lo[k] =
        std::nextafter(static_cast<float>(lo[k] - pad), -std::numeric_limits<float>::infinity());
    node.hi[k] =
        std::nextafter(static_cast<float>(hi[k] + pad), std::numeric_limits<float>::infinity());
  }
}

bool TriangleBvh::refit(const MatX3d& V, const MatX3i& F) {
  // The faces a new tree would index must be the ones indexed.
  std::vector<char> indexed(static_cast<std::size_t>(F.rows()), 0);
  for (const int f : tri_face_) {
    if (f >= F.rows()) return false;
    indexed[static_cast<std::size_t>(f)] = 1;
  }
  for (int f = 0; f < F.rows(); ++f) {
    const Vec3 p = V.row(F(f, 0)).transpose(), q = V.row(F(f, 1)).transpose(),
               r = V.row(F(f, 2)).transpose();
    if (indexable(p, q, r) != (indexed[static_cast<std::size_t>(f)] != 0)) return false;
  }
  for (std::size_t i = 0; i < tri_.size(); ++i) {
    const int f = tri_face_[i];
    tri_[i] = {V.row(F(f, 0)).transpose(), V.row(F(f, 1)).transpose(), V.row(F(f, 2)).transpose()};
  }
  // Children follow their parent: from the last node back, each node's children are done.
  // The exact double-precision bounds of each node are kept, so that every box is padded from
  // its own extent, as a new tree's is.
  std::vector<Vec3> lo(nodes_.size()), hi(nodes_.size());
  for (std::size_t n = nodes_.size(); n-- > 0;) {
    Node& node = nodes_[n];
    if (node.count > 0) {
      Vec3 a = Vec3::Constant(kInf), b = Vec3::Constant(-kInf);
      for (int i = node.first; i < node.first + node.count; ++i) {
        const Triangle& t = tri_[static_cast<std::size_t>(i)];
        a = a.cwiseMin(t.a).cwiseMin(t.b).cwiseMin(t.c);
        b = b.cwiseMax(t.a).cwiseMax(t.b).cwiseMax(t.c);
      }
      lo[n] = a, hi[n] = b;
    } else {
      const std::size_t c1 = n + 1, c2 = static_cast<std::size_t>(node.first);
      lo[n] = lo[c1].cwiseMin(lo[c2]), hi[n] = hi[c1].cwiseMax(hi[c2]);
    }
    set_box(node, lo[n], hi[n]);
  }
  return true;
}

void TriangleBvh::build(const MatX3d& V, const MatX3i& F, const Extents& ext,
                        std::vector<int>& order, int begin, int end, int depth) {
  const std::vector<Vec3>& centroid = ext.centroid;
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back({});
  Vec3 lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf), clo = lo, chi = hi;
  for (int i = begin; i < end; ++i) {
    const auto f = static_cast<std::size_t>(order[static_cast<std::size_t>(i)]);
    lo = lo.cwiseMin(ext.lo[f]), hi = hi.cwiseMax(ext.hi[f]);
    clo = clo.cwiseMin(centroid[static_cast<std::size_t>(f)]),
    chi = chi.cwiseMax(centroid[static_cast<std::size_t>(f)]);
  }
  set_box(nodes_[index], lo, hi);
  if (end - begin <= kLeafSize) {
    nodes_[index].first = static_cast<std::int32_t>(tri_face_.size());
    nodes_[index].count = end - begin;
    for (int i = begin; i < end; ++i) {
      const int f = order[static_cast<std::size_t>(i)];
      tri_.push_back(
          {V.row(F(f, 0)).transpose(), V.row(F(f, 1)).transpose(), V.row(F(f, 2)).transpose()});
      tri_face_.push_back(f);
    }
    return;
  }
  // Split by the surface-area heuristic over 16 bins of the centroids' widest extent: for
  // rays cast through long limbs, a median split cost twice as many box and triangle tests.
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (chi[k] - clo[k] > chi[axis] - clo[axis]) axis = k;
  const double extent = chi[axis] - clo[axis];
  int mid = begin + (end - begin) / 2;
  // Below kSahDepth levels only median splits, which bound the depth (and the traversal's stack).
  if (extent > 0.0 && depth < kSahDepth) {
    constexpr int kBins = 16;
    struct Bin {
      Vec3 lo = Vec3::Constant(kInf), hi = Vec3::Constant(-kInf);
      int n = 0;
    };
    Bin bins[kBins];
    auto bin_of = [&](int f) {
      const int b = static_cast<int>(
          kBins * (centroid[static_cast<std::size_t>(f)][axis] - clo[axis]) / extent);
      return std::clamp(b, 0, kBins - 1);
    };
    for (int i = begin; i < end; ++i) {
      const int f = order[static_cast<std::size_t>(i)];
      Bin& b = bins[bin_of(f)];
      ++b.n;
      b.lo = b.lo.cwiseMin(ext.lo[static_cast<std::size_t>(f)]),
      b.hi = b.hi.cwiseMax(ext.hi[static_cast<std::size_t>(f)]);
    }
    auto area = [](const Vec3& lo, const Vec3& hi) {
      const Vec3 e = (hi - lo).cwiseMax(0.0);
      return e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
    };
    // Cost of each split plane between bins s-1 and s: area × count on both sides.
    double right_cost[kBins] = {};
    Vec3 lo_r = Vec3::Constant(kInf), hi_r = Vec3::Constant(-kInf);
    int n_r = 0;
    for (int s = kBins - 1; s > 0; --s) {
      lo_r = lo_r.cwiseMin(bins[s].lo), hi_r = hi_r.cwiseMax(bins[s].hi), n_r += bins[s].n;
      right_cost[s] = n_r > 0 ? area(lo_r, hi_r) * n_r : 0.0;
    }
    Vec3 lo_l = Vec3::Constant(kInf), hi_l = Vec3::Constant(-kInf);
    int n_l = 0, best_split = -1;
    double best_cost = kInf;
    for (int s = 1; s < kBins; ++s) {
      lo_l = lo_l.cwiseMin(bins[s - 1].lo), hi_l = hi_l.cwiseMax(bins[s - 1].hi),
      n_l += bins[s - 1].n;
      if (n_l == 0 || n_l == end - begin) continue;
      const double cost = area(lo_l, hi_l) * n_l + right_cost[s];
      if (cost < best_cost) best_cost = cost, best_split = s;
    }
    if (best_split > 0) {
      const auto split = std::partition(order.begin() + begin, order.begin() + end,
                                        [&](int f) { return bin_of(f) < best_split; });
      mid = static_cast<int>(split - order.begin());
    }
  }
  if (mid == begin || mid == end) {
    // All centroids in one bin (or at one point): halve by position, ties by face id.
    mid = begin + (end - begin) / 2;
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&](int x, int y) {
                       const double cx = centroid[static_cast<std::size_t>(x)][axis],
                                    cy = centroid[static_cast<std::size_t>(y)][axis];
                       return cx < cy || (cx == cy && x < y);
                     });
  }
  build(V, F, ext, order, begin, mid, depth + 1);  // the first child follows its parent
  nodes_[index].first = static_cast<std::int32_t>(nodes_.size());
  nodes_[index].count = 0;
  build(V, F, ext, order, mid, end, depth + 1);
}

TriangleBvh::Hit TriangleBvh::first_hit(const Vec3& o, const Vec3& d, int skip_face) const {
  Hit best;
  if (nodes_.empty() || !(d.squaredNorm() > 0.0) || !o.allFinite() || !d.allFinite()) return best;
  // Entry parameter of the ray into a box, or +inf for a miss or one beyond `limit`. Branch
  // free: an axis the ray is parallel to gets a huge finite inverse, so a box the ray runs
  // outside of gives an empty interval there and one it runs inside an unbounded one.
  double inv[3], org[3];
  for (int k = 0; k < 3; ++k) {
    inv[k] = d[k] != 0.0 ? 1.0 / d[k] : std::copysign(1e300, d[k]);
    org[k] = o[k];
  }
  auto enter = [&](const Node& n, double limit) {
    double t0 = 0.0, t1 = limit;
    for (int k = 0; k < 3; ++k) {
      const double ta = (n.lo[k] - org[k]) * inv[k], tb = (n.hi[k] - org[k]) * inv[k];
      t0 = std::max(t0, std::min(ta, tb)), t1 = std::min(t1, std::max(ta, tb));
    }
    return t0 <= t1 ? t0 : kInf;
  };
  // The watertight test's per-ray set-up: kz the direction's dominant axis, a shear that makes
  // the ray the +z axis of a frame with origin o.
  int kz = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(d[k]) > std::abs(d[kz])) kz = k;
  int kx = (kz + 1) % 3, ky = (kx + 1) % 3;
  if (d[kz] < 0) std::swap(kx, ky);  // keeps the winding, so the signs below mean the same
  const double sx = d[kx] / d[kz], sy = d[ky] / d[kz], sz = 1.0 / d[kz];
  double best_t = kInf;
  auto test = [&](std::size_t i) {
    const Triangle& tr = tri_[i];
    const Vec3 A = tr.a - o, B = tr.b - o, C = tr.c - o;
    const double ax = A[kx] - sx * A[kz], ay = A[ky] - sy * A[kz];
    const double bx = B[kx] - sx * B[kz], by = B[ky] - sy * B[kz];
    const double cx = C[kx] - sx * C[kz], cy = C[ky] - sy * C[kz];
    const double u = cx * by - cy * bx, v = ax * cy - ay * cx, w = bx * ay - by * ax;
    if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0)) return;
    const double det = u + v + w;
    if (det == 0.0) return;  // the ray lies in the triangle's plane (CGAL: a segment, not used)
    const double T = u * (sz * A[kz]) + v * (sz * B[kz]) + w * (sz * C[kz]);
    const double t = T / det;
    if (t > 0.0 && t < best_t) best_t = t, best.face = tri_face_[i];
  };
  // Nodes to visit with their entry parameter: at most one waiting per level, and fewer than
  // 80 levels (kSahDepth), so the stack never fills.
  int stack_node[128];  // uninitialized: a value-initialized array of pairs cost a fifth of a ray
  double stack_t[128];
  int top = 0;
  if (const double t0 = enter(nodes_[0], kInf); t0 < kInf) stack_node[top] = 0, stack_t[top++] = t0;
  while (top > 0) {
    --top;
    const int at = stack_node[top];
    const double t_enter = stack_t[top];
    if (t_enter > best_t) continue;  // a nearer hit was found after it was pushed
    const Node& n = nodes_[static_cast<std::size_t>(at)];
    if (n.count > 0) {
      for (std::int32_t i = n.first; i < n.first + n.count; ++i)
        if (tri_face_[static_cast<std::size_t>(i)] != skip_face) test(static_cast<std::size_t>(i));
      continue;
    }
    const int near_child = static_cast<int>(&n - nodes_.data()) + 1, far_child = n.first;
    double tn = enter(nodes_[static_cast<std::size_t>(near_child)], best_t);
    double tf = enter(nodes_[static_cast<std::size_t>(far_child)], best_t);
    int first = near_child, second = far_child;
    if (tf < tn) std::swap(tn, tf), std::swap(first, second);
    // The nearer box is taken first; the other waits on the stack.
    if (tf < kInf) stack_node[top] = second, stack_t[top++] = tf;
    if (tn < kInf) stack_node[top] = first, stack_t[top++] = tn;
  }
  best.t = best.face >= 0 ? best_t : 0.0;
  return best;
}

}  // namespace skelsym::detail
