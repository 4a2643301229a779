#pragma once
/// \file
/// Quadratic assignment between a graph and its clone (self-matching), behind one interface.
///
/// SIS §4.1 matches the end nodes of a skeleton to themselves: J(M) = Σ K_p + Σ K_e over an
/// n²×n² affinity matrix. The problem is built by backbone detection; this module only solves
/// it, with interchangeable solvers (factorized graph matching as in the paper
/// \cite zhou2012fgm, spectral matching \cite leordeanu2005spectral + IPFP
/// \cite leordeanu2009ipfp, exact branch and bound for small n). docs/matching.md compares them.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace skelsym {

/// max over one-to-one assignments x (n² indicator, x[i*n + j] = 1 when i maps to j) of
/// J(x) = xᵀ W x. W is symmetric; W(a, a) holds the node affinity of assignment a, and an edge
/// affinity K_e between assignments a ≠ b is stored as K_e / 2 in both W(a, b) and W(b, a), so
/// that xᵀWx = Σ K_p + Σ K_e. An assignment a with W(a, a) == 0 is forbidden.
struct MatchingProblem {
  int n = 0;                        ///< nodes per side
  Eigen::SparseMatrix<double> W;    ///< n² by n², symmetric, non-negative
  [[nodiscard]] static int index(int n, int i, int j) { return i * n + j; }
};

/// What a solver found.
struct MatchingResult {
  std::vector<int> assignment;  ///< #n: node i maps to assignment[i]; a permutation of 0..n-1
  double objective = 0.0;       ///< J = xᵀ W x of `assignment`
  int iterations = 0;            ///< IPFP / Frank-Wolfe iterations; exact: 0
  bool converged = true;        ///< exact: the search finished (else: best found, see `optimal`)
  std::string solver;           ///< "fgm", "spectral-ipfp", "exact"
  bool optimal = false;         ///< proven optimal (exact search that finished)
  long long search_nodes = 0;   ///< exact: branch-and-bound nodes visited
  double seconds = 0.0;         ///< wall-clock time of solve()
};

/// J(x) = xᵀWx for a permutation `assignment` (#n). \throw InvalidInput if W is not n² by n²
/// or `assignment` is not a permutation of 0..n-1.
double matching_objective(const MatchingProblem& problem, const std::vector<int>& assignment);

/// Solver interface: stateless apart from its options, so one instance may serve many problems.
class GraphMatcher {
 public:
  virtual ~GraphMatcher() = default;
  /// \pre problem.W is n² by n², symmetric, non-negative; every node has at least one allowed
  ///      assignment (W(a,a) > 0), e.g. itself.
  /// \throw InvalidInput if the problem is malformed.
  [[nodiscard]] virtual MatchingResult solve(const MatchingProblem& problem) const = 0;
  [[nodiscard]] virtual std::string name() const = 0;
};

/// Which solver; `Auto` is exact for n ≤ exact_max_nodes and FGM (the measured-best heuristic,
/// docs/matching.md) otherwise.
enum class MatcherKind { Auto, Fgm, SpectralIpfp, Exact };

/// Options common to the solvers (each uses what applies to it).
struct MatcherOptions {
  int max_iterations = 100;        ///< outer iterations of the iterative solvers
  double tolerance = 1e-9;         ///< relative objective change that counts as converged
  int exact_max_nodes = 12;        ///< Auto: exact search up to this n
  bool involutions_only = false;   ///< exact: restrict to a(a(i)) = i (reflections: pairs and
                                   ///< fixed points). The heuristics do not enforce it.
  long long exact_max_search_nodes = 2000000;  ///< exact: node budget; beyond it the search stops
                                   ///< and returns the best found (converged = optimal = false)
  int spectral_iterations = 60;    ///< power iterations for the principal eigenvector
  int fgm_alpha_steps = 11;        ///< FGM: α values 0, 1/(s−1), ..., 1 on the path
  int fgm_fw_iterations = 15;      ///< FGM: Frank-Wolfe (away-step) iterations per α at most
};

/// Makes a solver. \throw InvalidInput for an unknown kind.
std::unique_ptr<GraphMatcher> make_matcher(MatcherKind kind, const MatcherOptions& options = {});

/// "auto", "fgm", "spectral-ipfp" / "ipfp", "exact" → kind. \throw InvalidInput otherwise.
MatcherKind matcher_kind_from_string(const std::string& name);

}  // namespace skelsym
