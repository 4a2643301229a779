#pragma once
// Internal: the shortest-augmenting-path Hungarian kernel shared by max_weight_assignment and
// the per-component discretization of the iterative matchers. Kept allocation-free for the
// caller (workspace passed in) because IPFP/FGM call it hundreds of times per solve.

#include <vector>

namespace skelsym::detail {

/// Reusable buffers for lap_min.
struct LapWorkspace {
  std::vector<double> u, v, minv;
  std::vector<int> p, way;
  std::vector<char> used;
};

/// Minimizes Σ cost[i*c + σ(i)] over injective σ: rows → cols, r ≤ c, all entries finite.
/// Writes σ into `out` (#r). O(r² c).
void lap_min(int r, int c, const double* cost, int* out, LapWorkspace& ws);

}  // namespace skelsym::detail
