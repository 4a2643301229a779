#include "detail/compact_problem.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "skelsym/core/exceptions.h"

namespace skelsym::detail {
namespace {

int find_root(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace

CompactProblem compact(const MatchingProblem& problem) {
  const int n = problem.n;
  if (n < 1) throw InvalidInput("graph matching: n = " + std::to_string(n) + " (need n >= 1)");
  const long long nn = static_cast<long long>(n) * n;
  const auto& W = problem.W;
  if (W.rows() != nn || W.cols() != nn)
    throw InvalidInput("graph matching: W is " + std::to_string(W.rows()) + " by " +
                       std::to_string(W.cols()) + ", expected n² by n² = " + std::to_string(nn) +
                       " by " + std::to_string(nn));
  double scale = 0.0;
  for (int k = 0; k < W.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(W, k); it; ++it) {
      const double v = it.value();
      if (!std::isfinite(v) || v < 0.0)
        throw InvalidInput("graph matching: W(" + std::to_string(it.row()) + ", " +
                           std::to_string(it.col()) + ") = " + std::to_string(v) +
                           " (affinities must be finite and non-negative)");
      scale = std::max(scale, v);
    }
  const double sym_tol = 1e-9 * scale;
  for (int k = 0; k < W.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(W, k); it; ++it) {
      if (it.row() == it.col()) continue;
      if (std::abs(W.coeff(it.col(), it.row()) - it.value()) > sym_tol)
        throw InvalidInput("graph matching: W is not symmetric at (" + std::to_string(it.row()) +
                           ", " + std::to_string(it.col()) + ") (store K_e/2 in both halves)");
    }

  CompactProblem cp;
  cp.n = n;
  cp.id.assign(static_cast<std::size_t>(nn), -1);
  cp.row_opts.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const int a = MatchingProblem::index(n, i, j);
      const double d = W.coeff(a, a);
      if (d > 0.0) {
        cp.id[a] = cp.m++;
        cp.row.push_back(i);
        cp.col.push_back(j);
        cp.kp.push_back(d);
        cp.row_opts[i].push_back(cp.id[a]);
      }
    }
    if (cp.row_opts[i].empty())
      throw InvalidInput("graph matching: node " + std::to_string(i) +
                         " has no allowed assignment (W(a,a) > 0); allow at least itself");
  }

  // Pairwise terms; entries touching a forbidden assignment or pairing two assignments that
  // share a row or a column can never be active in a permutation, so they are dropped.
  std::vector<std::vector<std::pair<int, double>>> lists(static_cast<std::size_t>(cp.m));
  for (int k = 0; k < W.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(W, k); it; ++it) {
      const int ra = static_cast<int>(it.row());
      const int cb = static_cast<int>(it.col());
      if (ra == cb || it.value() <= 0.0) continue;
      const int a = cp.id[ra];
      const int b = cp.id[cb];
      if (a < 0 || b < 0 || cp.row[a] == cp.row[b] || cp.col[a] == cp.col[b]) continue;
      lists[a].emplace_back(b, it.value());
    }
  cp.adj_begin.assign(static_cast<std::size_t>(cp.m) + 1, 0);
  for (int a = 0; a < cp.m; ++a) {
    auto& l = lists[a];
    std::sort(l.begin(), l.end());
    cp.adj_begin[a + 1] = cp.adj_begin[a] + static_cast<int>(l.size());
    for (const auto& [b, w] : l) {
      cp.adj.push_back(b);
      cp.adj_w.push_back(w);
    }
  }

  // Components: rows 0..n-1, columns n..2n-1.
  std::vector<int> parent(static_cast<std::size_t>(2 * n));
  std::iota(parent.begin(), parent.end(), 0);
  for (int a = 0; a < cp.m; ++a) {
    const int x = find_root(parent, cp.row[a]);
    const int y = find_root(parent, n + cp.col[a]);
    if (x != y) parent[std::max(x, y)] = std::min(x, y);
  }
  std::vector<int> comp_of(static_cast<std::size_t>(2 * n), -1);
  for (int v = 0; v < 2 * n; ++v) {
    const int root = find_root(parent, v);
    if (comp_of[root] < 0) {
      comp_of[root] = static_cast<int>(cp.components.size());
      cp.components.emplace_back();
    }
    auto& c = cp.components[comp_of[root]];
    (v < n ? c.rows : c.cols).push_back(v < n ? v : v - n);
  }
  for (const auto& c : cp.components)
    if (c.rows.size() != c.cols.size())
      throw InvalidInput("graph matching: no permutation uses only allowed assignments (W(a,a) "
                         "> 0); allow every node to map to itself");
  // Equal sizes do not guarantee a perfect matching (Hall): check with one LAP.
  {
    CompactLap lap(cp);
    std::vector<int> ids;
    lap.solve(std::vector<double>(static_cast<std::size_t>(cp.m), 0.0), ids);
    for (int i = 0; i < n; ++i)
      if (ids[i] < 0)
        throw InvalidInput("graph matching: no permutation uses only allowed assignments "
                           "(W(a,a) > 0); allow every node to map to itself");
  }
  return cp;
}

void multiply(const CompactProblem& cp, const std::vector<double>& x, std::vector<double>& y) {
  y.resize(x.size());
  for (int a = 0; a < cp.m; ++a) {
    double s = cp.kp[a] * x[a];
    for (int e = cp.adj_begin[a]; e < cp.adj_begin[a + 1]; ++e) s += cp.adj_w[e] * x[cp.adj[e]];
    y[a] = s;
  }
}

void multiply_edges(const CompactProblem& cp, const std::vector<double>& x,
                    std::vector<double>& y) {
  y.resize(x.size());
  for (int a = 0; a < cp.m; ++a) {
    double s = 0.0;
    for (int e = cp.adj_begin[a]; e < cp.adj_begin[a + 1]; ++e) s += cp.adj_w[e] * x[cp.adj[e]];
    y[a] = s;
  }
}

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) s += a[k] * b[k];
  return s;
}

double objective_of(const CompactProblem& cp, const std::vector<int>& ids,
                    std::vector<char>& mark) {
  for (const int a : ids) mark[a] = 1;
  double J = 0.0;
  for (const int a : ids) {
    J += cp.kp[a];
    for (int e = cp.adj_begin[a]; e < cp.adj_begin[a + 1]; ++e)
      if (mark[cp.adj[e]]) J += cp.adj_w[e];
  }
  for (const int a : ids) mark[a] = 0;
  return J;
}

void CompactLap::solve(const std::vector<double>& score, std::vector<int>& ids) {
  ids.assign(static_cast<std::size_t>(cp_.n), -1);
  for (const auto& comp : cp_.components) {
    const int k = static_cast<int>(comp.rows.size());
    if (k == 1) {
      ids[comp.rows[0]] = cp_.id[MatchingProblem::index(cp_.n, comp.rows[0], comp.cols[0])];
      continue;
    }
    double hi = 0.0, lo = 0.0;
    bool first = true;
    for (const int i : comp.rows)
      for (const int a : cp_.row_opts[i]) {
        hi = first ? score[a] : std::max(hi, score[a]);
        lo = first ? score[a] : std::min(lo, score[a]);
        first = false;
      }
    // Forbidden cells cost more than k allowed cells can win back (see hungarian.cpp).
    const double forbidden = (hi - lo) * (k + 2) + 1.0;
    cost_.assign(static_cast<std::size_t>(k) * k, forbidden);
    for (int r = 0; r < k; ++r)
      for (const int a : cp_.row_opts[comp.rows[r]]) {
        const int cc = static_cast<int>(
            std::lower_bound(comp.cols.begin(), comp.cols.end(), cp_.col[a]) - comp.cols.begin());
        cost_[static_cast<std::size_t>(r) * k + cc] = hi - score[a];
      }
    out_.assign(static_cast<std::size_t>(k), -1);
    lap_min(k, k, cost_.data(), out_.data(), ws_);
    for (int r = 0; r < k; ++r)
      ids[comp.rows[r]] = cp_.id[MatchingProblem::index(cp_.n, comp.rows[r], comp.cols[out_[r]])];
  }
}

std::vector<int> to_assignment(const CompactProblem& cp, const std::vector<int>& ids) {
  std::vector<int> out(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) out[i] = cp.col[ids[i]];
  return out;
}

}  // namespace skelsym::detail
