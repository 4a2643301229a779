#pragma once
// Internal: a MatchingProblem reduced to its allowed assignments. With n = 32 the full W is
// 1024 x 1024 but only ~5n assignments are allowed, so every solver works on this compact
// form: a dense index over allowed assignments and a CSR list of their pairwise terms.

#include <vector>

#include "lap_core.h"
#include "skelsym/matching/graph_matching.h"

namespace skelsym::detail {

struct CompactProblem {
  int n = 0;
  int m = 0;                              // allowed assignments
  std::vector<int> row, col;              // #m
  std::vector<double> kp;                 // #m, W(a, a) > 0
  std::vector<int> id;                    // #n*n: compact index of (i, j), or -1 if forbidden
  std::vector<std::vector<int>> row_opts; // #n: compact ids of row i, by increasing column
  // Pairwise terms W(a, b) between compatible assignments (different rows and columns), both
  // directions stored: xᵀWx = Σ kp x_a² + Σ_a Σ_{b ∈ adj(a)} w x_a x_b.
  std::vector<int> adj_begin;             // #m + 1
  std::vector<int> adj;
  std::vector<double> adj_w;
  // Connected components of the bipartite graph rows–columns of allowed assignments (a
  // permutation needs as many rows as columns in each; compact() checks it).
  struct Component {
    std::vector<int> rows, cols;
  };
  std::vector<Component> components;
};

/// Validates (throws InvalidInput) and compacts.
CompactProblem compact(const MatchingProblem& problem);

/// y = W x over the allowed assignments (x, y #m).
void multiply(const CompactProblem& cp, const std::vector<double>& x, std::vector<double>& y);

/// y = W₀ x, W₀ = W without its diagonal (the edge part; the node part is linear, kpᵀx).
void multiply_edges(const CompactProblem& cp, const std::vector<double>& x,
                    std::vector<double>& y);

double dot(const std::vector<double>& a, const std::vector<double>& b);

/// J of a permutation given per row as compact ids (#n); `mark` is a #m scratch array of zeros.
double objective_of(const CompactProblem& cp, const std::vector<int>& ids,
                    std::vector<char>& mark);

/// Linear assignment over allowed entries maximizing Σ score[a]; returns compact ids per row.
/// Sparse shortest augmenting paths (Jonker & Volgenant's augmentation, Dijkstra on the allowed
/// assignments only; a search never leaves its row's component): no dense n² cost matrix and
/// no "forbidden" cost. Deterministic: rows augmented in increasing order, ties by the first
/// column reached. Successive calls warm-start from the previous call's potentials and
/// assignment (exact: the result is an optimum either way; among tied optima the choice may
/// depend on the previous call, which is itself deterministic).
class CompactLap {
 public:
  explicit CompactLap(const CompactProblem& cp);
  void solve(const std::vector<double>& score, std::vector<int>& ids);

 private:
  const CompactProblem& cp_;
  std::vector<double> v_, d_;          // #n column potentials, Dijkstra distances
  std::vector<int> row_of_col_, pred_, unscanned_, ready_;  // #n
  std::vector<int> opt_of_row_;        // #n compact id assigned to row i, or -1
  std::vector<char> state_;            // #n 0 unreached, 1 reached, 2 final
  bool warm_ = false;                  // v_, row_of_col_, opt_of_row_ hold the previous solve
};

/// Compact ids → assignment per row (column of node i).
std::vector<int> to_assignment(const CompactProblem& cp, const std::vector<int>& ids);

}  // namespace skelsym::detail
