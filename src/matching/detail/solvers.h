#pragma once
// Internal: the solvers on the compact problem. graph_matching.cpp wraps them as GraphMatchers.

#include <vector>

#include "compact_problem.h"
#include "skelsym/matching/graph_matching.h"

namespace skelsym::detail {

/// Best discrete point met by an ascent, and how the ascent ended.
struct AscentOutcome {
  std::vector<int> ids;  // compact id per row of the best permutation met
  double objective = -1.0;
  int iterations = 0;
  bool converged = false;
};

/// Whether the permutation `ids` (compact ids per row) with objective J should replace `best`:
/// a higher J, or a J equal up to rounding (1e-12 relative) when `ids` is an involution and
/// best.ids is not. Self-matchings of limbs with forks have tied optima, some with longer cycles
/// (which the backbone's cleanup breaks up, losing J) and some reflections: prefer those.
bool improves(const CompactProblem& cp, double J, const std::vector<int>& ids, const AscentOutcome& best);

/// Frank-Wolfe ascent with exact line search on f(x) = kpᵀx + xᵀ(W₀ + μ diag(d))x over the
/// doubly-stochastic polytope of allowed assignments, from x (#m, updated in place). The linear
/// oracle is a LAP; every vertex it returns is a permutation whose true J updates `best`.
/// With μ = 0 this is IPFP (Leordeanu et al. 2009, MAP form: unary terms linear).
void ascend(const CompactProblem& cp, double mu, const std::vector<double>& d,
            std::vector<double>& x, int max_iterations, double tolerance, CompactLap& lap,
            AscentOutcome& best);

/// IPFP from a continuous start x0 (#m).
AscentOutcome ipfp(const CompactProblem& cp, std::vector<double> x0, int max_iterations,
                   double tolerance, CompactLap& lap);

/// Principal eigenvector of the compact W by power iteration from the uniform vector,
/// non-negative, scaled to sum n (the mass of a permutation).
std::vector<double> principal_eigenvector(const CompactProblem& cp, int iterations);

/// The uniform doubly-stochastic point on the allowed pattern (Sinkhorn from all ones).
std::vector<double> uniform_doubly_stochastic(const CompactProblem& cp);

MatchingResult solve_exact(const CompactProblem& cp, const MatcherOptions& options);
MatchingResult solve_spectral_ipfp(const CompactProblem& cp, const MatcherOptions& options);
MatchingResult solve_fgm(const CompactProblem& cp, const MatcherOptions& options);

}  // namespace skelsym::detail
