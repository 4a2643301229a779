#include "skelsym/skeleton/bones.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace skelsym {
namespace {

double distance_to_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// Iterative (explicit stack), so a long branch cannot overflow the call stack.
void rdp(const SkeletonGraph& g, const std::vector<int>& chain, double tol, std::vector<char>& keep) {
  std::vector<std::pair<int, int>> stack{{0, static_cast<int>(chain.size()) - 1}};
  while (!stack.empty()) {
    const auto [lo, hi] = stack.back();
    stack.pop_back();
    if (hi - lo < 2) continue;
    const Vec3 a = g.positions.row(chain[lo]).transpose();
    const Vec3 b = g.positions.row(chain[hi]).transpose();
    double worst = -1.0;
    int at = -1;
    for (int i = lo + 1; i < hi; ++i) {
      const double d = distance_to_segment(g.positions.row(chain[i]).transpose(), a, b);
      if (d > worst) worst = d, at = i;
    }
    if (worst > tol) {
      keep[at] = 1;
      stack.emplace_back(lo, at);
      stack.emplace_back(at, hi);
    }
  }
}

}  // namespace

std::vector<int> simplify_chain(const SkeletonGraph& g, const std::vector<int>& chain, double tolerance) {
  if (chain.empty()) return {};
  std::vector<char> keep(chain.size(), 0);
  keep.front() = keep.back() = 1;
  rdp(g, chain, tolerance, keep);
  std::vector<int> kept;
  for (int i = 0; i < static_cast<int>(chain.size()); ++i)
    if (keep[i]) kept.push_back(i);
  return kept;
}

BonePoint closest_on_bone(const SkeletonGraph& g, const Bone& bone, const Vec3& x) {
  BonePoint best;
  best.distance = std::numeric_limits<double>::infinity();
  best.point = g.positions.row(bone.nodes.front()).transpose();
  if (bone.nodes.size() == 1) {
    best.distance = (x - best.point).norm();
    return best;
  }
  // Compared squared (one square root per call, not per edge: the skinning and the reflection
  // ask this ~10^5 times per shape).
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < bone.nodes.size(); ++i) {
    const Vec3 p = g.positions.row(bone.nodes[i]).transpose(), q = g.positions.row(bone.nodes[i + 1]).transpose();
    const double l2 = (q - p).squaredNorm();
    const double f = l2 > 0 ? std::clamp((x - p).dot(q - p) / l2, 0.0, 1.0) : 0.0;
    const Vec3 c = p + f * (q - p);
    const double d2 = (x - c).squaredNorm();
    if (d2 < best_d2)
      best_d2 = d2, best.segment = static_cast<int>(i), best.fraction = f, best.point = c;
  }
  best.distance = std::sqrt(best_d2);
  return best;
}

BoneSet skeleton_bones(const SkeletonGraph& g, const KeyGraph& kg, double tolerance) {
  BoneSet s;
  const int n = g.num_nodes();
  s.node_bone.assign(n, -1);
  s.node_bones.assign(n, {});
  for (int b = 0; b < static_cast<int>(kg.branches.size()); ++b) {
    const std::vector<int>& chain = kg.branches[b].nodes;
    if (chain.size() < 2) continue;
    const std::vector<int> kept = simplify_chain(g, chain, tolerance);
    for (std::size_t k = 0; k + 1 < kept.size(); ++k) {
      Bone bone;
      bone.branch = b;
      bone.from = chain[kept[k]];
      bone.to = chain[kept[k + 1]];
      bone.nodes.assign(chain.begin() + kept[k], chain.begin() + kept[k + 1] + 1);
      const int id = static_cast<int>(s.bones.size());
      for (std::size_t i = 0; i < bone.nodes.size(); ++i) {
        const int node = bone.nodes[i];
        s.node_bones[node].push_back(id);
        if (i > 0 && i + 1 < bone.nodes.size()) s.node_bone[node] = id;
      }
      s.bones.push_back(std::move(bone));
    }
  }
  return s;
}

}  // namespace skelsym
