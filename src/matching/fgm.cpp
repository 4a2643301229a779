// Factorized graph matching, path following (Zhou & De la Torre 2012), directed-edge form.
//
// Reading implemented (docs/matching.md, "FGM"): the node affinity enters linearly,
// J_gm(x) = kpᵀx + xᵀW₀x (W₀: W without its diagonal), and every pairwise entry W(a, b),
// a = (i, i'), b = (j, j'), is the edge affinity K_q of the directed edge pair (i→j, i'→j').
// FGM factorizes K_q = Q₁ᵀQ₂ and relaxes with J_vex = J_gm − ½J_con (concave: the problem at
// α = 0 is convex) and J_cav = J_gm + ½J_con (convex: its maxima are permutations), where
// J_con(X) = Σ_k ‖P_k X‖² + ‖X R_k‖² is constant on permutations. We take the exact entrywise
// factorization (one rank-one term per non-zero of K_q, valid because K_q ≥ 0), for which
// J_con(X) = Σ_(i,j) X_ij² (r_i + c_j), r_i = Σ of W₀ over pairs whose first assignment lies in
// row i, c_j = Σ over pairs whose second assignment lies in column j. J_α = J_gm + (α − ½)J_con.
#include <algorithm>

#include "detail/solvers.h"

namespace skelsym::detail {

MatchingResult solve_fgm(const CompactProblem& cp, const MatcherOptions& options) {
  const int m = cp.m;
  std::vector<double> row_sum(static_cast<std::size_t>(cp.n), 0.0);
  std::vector<double> col_sum(static_cast<std::size_t>(cp.n), 0.0);
  for (int a = 0; a < m; ++a)
    for (int e = cp.adj_begin[a]; e < cp.adj_begin[a + 1]; ++e) {
      row_sum[cp.row[a]] += cp.adj_w[e];
      col_sum[cp.col[cp.adj[e]]] += cp.adj_w[e];
    }
  std::vector<double> d(static_cast<std::size_t>(m));
  for (int a = 0; a < m; ++a) d[a] = row_sum[cp.row[a]] + col_sum[cp.col[a]];

  CompactLap lap(cp);
  // Start as the reference implementation (gmIniUnif(Ct, 'doub')): uniform, doubly stochastic.
  std::vector<double> x = uniform_doubly_stochastic(cp);
  AscentOutcome path;
  const int steps = std::max(2, options.fgm_alpha_steps);
  for (int s = 0; s < steps; ++s) {
    const double alpha = double(s) / (steps - 1);
    ascend(cp, alpha - 0.5, d, x, options.fgm_fw_iterations, options.tolerance, lap, path);
  }
  // Final discretization of the α = 1 point (a vertex up to Frank-Wolfe's tolerance), then the
  // IPFP polish from the best permutation of the path.
  std::vector<int> ids;
  std::vector<char> mark(static_cast<std::size_t>(m), 0);
  lap.solve(x, ids);
  const double Jd = objective_of(cp, ids, mark);
  if (Jd > path.objective) {
    path.objective = Jd;
    path.ids = ids;
  }
  std::vector<double> b(static_cast<std::size_t>(m), 0.0);
  for (const int a : path.ids) b[a] = 1.0;
  AscentOutcome polish = ipfp(cp, b, options.max_iterations, options.tolerance, lap);
  if (path.objective >= polish.objective) {
    polish.ids = path.ids;
    polish.objective = path.objective;
  }
  MatchingResult r;
  r.assignment = to_assignment(cp, polish.ids);
  r.objective = polish.objective;
  r.iterations = path.iterations + polish.iterations;
  r.converged = polish.converged;
  r.solver = "fgm";
  return r;
}

}  // namespace skelsym::detail
