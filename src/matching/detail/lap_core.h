#pragma once
// Internal: the dense shortest-augmenting-path Hungarian kernel of max_weight_assignment. (The
// iterative matchers use the sparse, warm-started CompactLap of compact_problem.h instead.)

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
