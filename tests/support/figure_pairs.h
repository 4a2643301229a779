#pragma once
// Whether a backbone detection paired exactly a generated figure's left/right limbs, shared by
// the backbone and symmetrization tests.
#include <algorithm>
#include <set>
#include <utility>

#include "skelsym/backbone/backbone.h"
#include "support/figure_generator.h"

namespace skelsym::test {

/// The figure limb whose tip is nearest to `p` (-1 for a bare spine end or nothing within
/// 15% of the figure's size).
inline int limb_at(const Figure& f, const Vec3& p) {
  int best = -1;
  double d = 0.15 * f.size;
  for (const Limb& l : f.limbs)
    if ((l.tip - p).norm() < d) d = (l.tip - p).norm(), best = l.id;
  return best;
}

/// The limb-id pairs {min, max} a detection reported, by the limbs at its end nodes.
inline std::set<std::pair<int, int>> found_pairs(const Figure& f, const BackboneResult& b) {
  std::set<std::pair<int, int>> found;
  for (const auto& p : b.pairs) {
    const int x = limb_at(f, b.skeleton.positions.row(p.a_node).transpose());
    const int y = limb_at(f, b.skeleton.positions.row(p.b_node).transpose());
    found.insert({std::min(x, y), std::max(x, y)});
  }
  return found;
}

/// The figure's present left/right pairs as {min, max} limb ids.
inline std::set<std::pair<int, int>> expected_pairs(const Figure& f) {
  std::set<std::pair<int, int>> expected;
  for (const auto& p : f.pairs) expected.insert({std::min(p[0], p[1]), std::max(p[0], p[1])});
  return expected;
}

/// Solved: every present left/right pair matched and nothing else paired.
inline bool solved(const Figure& f, const BackboneResult& b) { return found_pairs(f, b) == expected_pairs(f); }

}  // namespace skelsym::test
