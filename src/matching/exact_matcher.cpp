// Exact branch and bound over permutations (optionally involutions) of allowed assignments.
#include <algorithm>
#include <limits>
#include <string>

#include "detail/solvers.h"
#include "skelsym/core/exceptions.h"

namespace skelsym::detail {
namespace {

class BranchAndBound {
 public:
  BranchAndBound(const CompactProblem& cp, const MatcherOptions& opt)
      : cp_(cp), involutions_(opt.involutions_only), budget_(opt.exact_max_search_nodes) {
    const auto n = static_cast<std::size_t>(cp.n);
    const auto m = static_cast<std::size_t>(cp.m);
    assigned_.assign(n, -1);
    col_used_.assign(n, 0);
    gain_.assign(m, 0.0);
    pot_.assign(m, 0.0);
    // pot[a]: Σ W(a, b) over b in rows still unassigned. Every unassigned pair (r, s) is worth at
    // most W(a_r, a_s) + W(a_s, a_r), split between the two rows' bounds.
    for (int a = 0; a < cp.m; ++a)
      for (int e = cp.adj_begin[a]; e < cp.adj_begin[a + 1]; ++e) pot_[a] += cp.adj_w[e];
    reverse_.assign(m, -1);
    for (int a = 0; a < cp.m; ++a)
      reverse_[a] = cp.id[MatchingProblem::index(cp.n, cp.col[a], cp.row[a])];
    // Most constrained rows first (fewest options; ties by index): small branching at the top.
    order_.resize(n);
    for (int i = 0; i < cp.n; ++i) order_[i] = i;
    std::stable_sort(order_.begin(), order_.end(), [&](int x, int y) {
      return cp.row_opts[x].size() < cp.row_opts[y].size();
    });
    double total = 0.0;
    for (const double k : cp.kp) total += k;
    eps_ = 1e-12 * std::max(1.0, total);
  }

  void run() { dfs(0, 0.0); }

  bool finished() const { return !aborted_; }
  long long nodes() const { return nodes_; }
  const std::vector<int>& best() const { return best_; }
  double best_value() const { return best_value_; }

 private:
  bool feasible(int a) const {
    const int r = cp_.row[a];
    const int c = cp_.col[a];
    if (col_used_[c]) return false;
    if (!involutions_ || c == r) return true;
    // i → j needs j → i: row j free and the reverse assignment allowed.
    return assigned_[c] < 0 && reverse_[a] >= 0;
  }

  double score(int a) const { return cp_.kp[a] + gain_[a] + pot_[a]; }

  void place(int a, double& J, int sign) {
    const int r = cp_.row[a];
    const int c = cp_.col[a];
    if (sign > 0) {
      J += cp_.kp[a] + gain_[a];
      assigned_[r] = c;
      col_used_[c] = 1;
    } else {
      assigned_[r] = -1;
      col_used_[c] = 0;
    }
    for (int e = cp_.adj_begin[a]; e < cp_.adj_begin[a + 1]; ++e)
      gain_[cp_.adj[e]] += sign * 2.0 * cp_.adj_w[e];
    for (const int o : cp_.row_opts[r])
      for (int e = cp_.adj_begin[o]; e < cp_.adj_begin[o + 1]; ++e)
        pot_[cp_.adj[e]] -= sign * cp_.adj_w[e];
    if (sign < 0) J -= cp_.kp[a] + gain_[a];
  }

  // Admissible: each unassigned row independently takes its best feasible option.
  double bound(double J) const {
    double ub = J;
    for (int i = 0; i < cp_.n; ++i) {
      if (assigned_[i] >= 0) continue;
      double best = -std::numeric_limits<double>::infinity();
      for (const int o : cp_.row_opts[i])
        if (feasible(o)) best = std::max(best, score(o));
      if (best == -std::numeric_limits<double>::infinity()) return best;
      ub += best;
    }
    return ub;
  }

  void dfs(int depth, double J) {
    if (aborted_) return;
    if (++nodes_ > budget_) {
      aborted_ = true;
      return;
    }
    while (depth < cp_.n && assigned_[order_[depth]] >= 0) ++depth;
    if (depth == cp_.n) {
      if (J > best_value_ + eps_ || best_.empty()) {
        best_value_ = J;
        best_.assign(static_cast<std::size_t>(cp_.n), -1);
        for (int i = 0; i < cp_.n; ++i)
          best_[i] = cp_.id[MatchingProblem::index(cp_.n, i, assigned_[i])];
      }
      return;
    }
    const int r = order_[depth];
    std::vector<std::pair<double, int>> children;
    for (const int o : cp_.row_opts[r])
      if (feasible(o)) children.emplace_back(-score(o), o);  // best first; ties: lower column
    std::sort(children.begin(), children.end());
    for (const auto& ch : children) {
      const int a = ch.second;
      const int partner = (involutions_ && cp_.col[a] != r) ? reverse_[a] : -1;
      double Jc = J;
      place(a, Jc, +1);
      if (partner >= 0) place(partner, Jc, +1);
      if (best_.empty() || bound(Jc) > best_value_ + eps_) dfs(depth + 1, Jc);
      if (partner >= 0) place(partner, Jc, -1);
      place(a, Jc, -1);
      if (aborted_) return;
    }
  }

  const CompactProblem& cp_;
  bool involutions_;
  long long budget_;
  std::vector<int> assigned_, order_, reverse_, best_;
  std::vector<char> col_used_;
  std::vector<double> gain_, pot_;
  double best_value_ = -std::numeric_limits<double>::infinity();
  double eps_ = 0.0;
  long long nodes_ = 0;
  bool aborted_ = false;
};

}  // namespace

MatchingResult solve_exact(const CompactProblem& cp, const MatcherOptions& options) {
  BranchAndBound bb(cp, options);
  bb.run();
  MatchingResult r;
  r.solver = "exact";
  r.search_nodes = bb.nodes();
  r.converged = bb.finished();
  r.optimal = bb.finished() && !bb.best().empty();
  if (!bb.best().empty()) {
    r.assignment = to_assignment(cp, bb.best());
    r.objective = bb.best_value();
  }
  if (bb.finished() && bb.best().empty())
    throw InvalidInput("graph matching: no involution (a(a(i)) = i) uses only allowed "
                       "assignments; allow every node to map to itself");
  // Budget exhausted: keep the better of the incumbent and spectral+IPFP, flagged non-optimal.
  if (!bb.finished()) {
    MatchingResult h = solve_spectral_ipfp(cp, options);
    bool acceptable = true;
    if (options.involutions_only)
      for (int i = 0; i < cp.n; ++i)
        if (h.assignment[h.assignment[i]] != i) acceptable = false;
    if (acceptable && (r.assignment.empty() || h.objective > r.objective)) {
      r.assignment = h.assignment;
      r.objective = h.objective;
      r.iterations = h.iterations;
    }
    if (r.assignment.empty())
      throw SolverError("exact graph matching: no involution found within " +
                        std::to_string(options.exact_max_search_nodes) +
                        " search nodes; raise exact_max_search_nodes");
  }
  return r;
}

}  // namespace skelsym::detail
