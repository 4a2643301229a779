#include "skelsym/matching/graph_matching.h"

#include <algorithm>
#include <cctype>
#include <string>

#include "detail/compact_problem.h"
#include "detail/solvers.h"
#include "skelsym/core/exceptions.h"
#include "skelsym/core/stopwatch.h"

namespace skelsym {
namespace {

class Matcher final : public GraphMatcher {
 public:
  Matcher(MatcherKind kind, const MatcherOptions& options) : kind_(kind), options_(options) {}

  MatchingResult solve(const MatchingProblem& problem) const override {
    Stopwatch clock;
    const detail::CompactProblem cp = detail::compact(problem);
    MatchingResult r;
    switch (resolve(cp.n)) {
      case MatcherKind::Exact: r = detail::solve_exact(cp, options_); break;
      case MatcherKind::Fgm: r = detail::solve_fgm(cp, options_); break;
      default: r = detail::solve_spectral_ipfp(cp, options_); break;
    }
    r.seconds = clock.seconds();
    return r;
  }

  std::string name() const override {
    switch (kind_) {
      case MatcherKind::Auto: return "auto";
      case MatcherKind::Fgm: return "fgm";
      case MatcherKind::SpectralIpfp: return "spectral-ipfp";
      case MatcherKind::Exact: return "exact";
    }
    return "auto";
  }

 private:
  MatcherKind resolve(int n) const {
    if (kind_ != MatcherKind::Auto) return kind_;
    // Measured (docs/matching.md): FGM reached the exact optimum on every benchmark problem;
    // spectral+IPFP is 2-3x faster but missed it by up to 9% on a few.
    return n <= options_.exact_max_nodes ? MatcherKind::Exact : MatcherKind::Fgm;
  }

  MatcherKind kind_;
  MatcherOptions options_;
};

}  // namespace

double matching_objective(const MatchingProblem& problem, const std::vector<int>& assignment) {
  const int n = problem.n;
  const long long nn = static_cast<long long>(n) * n;
  if (n < 1 || problem.W.rows() != nn || problem.W.cols() != nn)
    throw InvalidInput("matching_objective: W must be n² by n² with n >= 1");
  if (static_cast<int>(assignment.size()) != n)
    throw InvalidInput("matching_objective: assignment has " + std::to_string(assignment.size()) +
                       " entries, expected n = " + std::to_string(n));
  std::vector<char> seen(static_cast<std::size_t>(n), 0);
  for (const int j : assignment) {
    if (j < 0 || j >= n || seen[j])
      throw InvalidInput("matching_objective: assignment is not a permutation of 0..n-1");
    seen[j] = 1;
  }
  // Σ of W over the selected rows and columns: the n selected columns are scanned once instead
  // of n² lookups.
  std::vector<char> selected(static_cast<std::size_t>(nn), 0);
  for (int i = 0; i < n; ++i) selected[static_cast<std::size_t>(MatchingProblem::index(n, i, assignment[i]))] = 1;
  double J = 0.0;
  for (int i = 0; i < n; ++i)
    for (Eigen::SparseMatrix<double>::InnerIterator it(problem.W, MatchingProblem::index(n, i, assignment[i])); it; ++it)
      if (selected[static_cast<std::size_t>(it.index())]) J += it.value();
  return J;
}

std::unique_ptr<GraphMatcher> make_matcher(MatcherKind kind, const MatcherOptions& options) {
  switch (kind) {
    case MatcherKind::Auto:
    case MatcherKind::Fgm:
    case MatcherKind::SpectralIpfp:
    case MatcherKind::Exact: break;
    default: throw InvalidInput("make_matcher: unknown matcher kind");
  }
  if (options.exact_max_search_nodes < 1 || options.max_iterations < 1)
    throw InvalidInput("make_matcher: max_iterations and exact_max_search_nodes must be >= 1");
  return std::make_unique<Matcher>(kind, options);
}

MatcherKind matcher_kind_from_string(const std::string& name) {
  std::string s = name;
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  if (s == "auto") return MatcherKind::Auto;
  if (s == "fgm") return MatcherKind::Fgm;
  if (s == "spectral-ipfp" || s == "ipfp" || s == "spectral") return MatcherKind::SpectralIpfp;
  if (s == "exact") return MatcherKind::Exact;
  throw InvalidInput("unknown graph matcher '" + name +
                     "' (expected auto, fgm, spectral-ipfp, ipfp or exact)");
}

}  // namespace skelsym
