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
  // One pass over the non-zeros: values, scale, and the diagonal (the node affinities).
  std::vector<double> diag(static_cast<std::size_t>(nn), 0.0);
  double scale = 0.0;
  for (int k = 0; k < W.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(W, k); it; ++it) {
      const double v = it.value();
      if (!std::isfinite(v) || v < 0.0)
        throw InvalidInput("graph matching: W(" + std::to_string(it.row()) + ", " +
                           std::to_string(it.col()) + ") = " + std::to_string(v) +
                           " (affinities must be finite and non-negative)");
      scale = std::max(scale, v);
      if (it.row() == it.col()) diag[static_cast<std::size_t>(k)] = v;
    }
  // Symmetry: column k of W against column k of Wᵀ (row k of W), merged in index order.
  {
    const double sym_tol = 1e-9 * scale;
    const Eigen::SparseMatrix<double> Wt = W.transpose();
    for (int k = 0; k < W.outerSize(); ++k) {
      Eigen::SparseMatrix<double>::InnerIterator x(W, k), y(Wt, k);
      while (x || y) {
        long long r;
        double vx = 0.0, vy = 0.0;
        if (x && (!y || x.index() <= y.index())) {
          r = x.index();
          vx = x.value();
          if (y && y.index() == r) vy = y.value(), ++y;
          ++x;
        } else {
          r = y.index();
          vy = y.value();
          ++y;
        }
        if (std::abs(vx - vy) > sym_tol)
          throw InvalidInput("graph matching: W is not symmetric at (" + std::to_string(r) +
                             ", " + std::to_string(k) + ") (store K_e/2 in both halves)");
      }
    }
  }

  CompactProblem cp;
  cp.n = n;
  cp.id.assign(static_cast<std::size_t>(nn), -1);
  cp.row_opts.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const int a = MatchingProblem::index(n, i, j);
      const double d = diag[static_cast<std::size_t>(a)];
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
  // share a row or a column can never be active in a permutation, so they are dropped. Column
  // k of W lists W(r, k) = W(k, r) (symmetric, checked above) by increasing r, i.e. the terms of
  // assignment id[k] by increasing compact id: the CSR rows come out in order.
  cp.adj_begin.assign(static_cast<std::size_t>(cp.m) + 1, 0);
  for (int k = 0; k < W.outerSize(); ++k) {
    const int a = cp.id[static_cast<std::size_t>(k)];
    if (a < 0) continue;
    for (Eigen::SparseMatrix<double>::InnerIterator it(W, k); it; ++it) {
      const int b = cp.id[static_cast<std::size_t>(it.index())];
      if (b < 0 || it.value() <= 0.0 || cp.row[a] == cp.row[b] || cp.col[a] == cp.col[b]) continue;
      cp.adj.push_back(b);
      cp.adj_w.push_back(it.value());
    }
    cp.adj_begin[a + 1] = static_cast<int>(cp.adj.size());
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

CompactLap::CompactLap(const CompactProblem& cp) : cp_(cp) {
  const auto n = static_cast<std::size_t>(cp.n);
  v_.resize(n);
  d_.resize(n);
  row_of_col_.resize(n);
  pred_.resize(n);
  opt_of_row_.resize(n);
  state_.resize(n);
  unscanned_.reserve(n);
  ready_.reserve(n);
}

void CompactLap::solve(const std::vector<double>& score, std::vector<int>& ids) {
  // Minimizes Σ cost, cost = −score, over perfect matchings on the allowed assignments. Column
  // potentials v keep the reduced costs cost(i, j) − v_j − u_i ≥ 0, u_i = cost of row i's
  // assignment − v of its column (JV's implicit row potentials), so each augmentation is a
  // Dijkstra from a free row over the allowed entries only.
  const int n = cp_.n;
  ids.assign(static_cast<std::size_t>(n), -1);
  if (!warm_) {
    std::fill(v_.begin(), v_.end(), 0.0);
    std::fill(row_of_col_.begin(), row_of_col_.end(), -1);
    std::fill(opt_of_row_.begin(), opt_of_row_.end(), -1);
    std::fill(state_.begin(), state_.end(), 0);
  } else {
    // Warm start from the previous call (the ascent's scores change a little per iteration):
    // with the previous column potentials v, a row keeps its previous column when that column
    // is still its cheapest in reduced cost (u_i = min_j cost − v_j then makes the kept pairs
    // tight and every reduced cost non-negative: dual feasible); the others are augmented.
    for (int i = 0; i < n; ++i) {
      const int a0 = opt_of_row_[i];
      if (a0 < 0) continue;
      const double c0 = -score[a0] - v_[cp_.col[a0]];
      bool keep = true;
      for (const int a : cp_.row_opts[static_cast<std::size_t>(i)])
        if (-score[a] - v_[cp_.col[a]] < c0) {
          keep = false;
          break;
        }
      if (!keep) {
        row_of_col_[cp_.col[a0]] = -1;
        opt_of_row_[i] = -1;
      }
    }
  }
  warm_ = true;
  for (int f = 0; f < n; ++f) {
    if (opt_of_row_[f] >= 0) continue;
    const auto& opts = cp_.row_opts[static_cast<std::size_t>(f)];
    if (opts.size() == 1 && row_of_col_[cp_.col[opts[0]]] < 0) {
      // A row with one option whose column is free: nothing to search (reduced costs of the
      // other rows are untouched; v of the column stays).
      const int j = cp_.col[opts[0]];
      row_of_col_[j] = f;
      opt_of_row_[f] = opts[0];
      continue;
    }
    unscanned_.clear();
    ready_.clear();
    for (const int a : opts) {
      const int j = cp_.col[a];
      d_[j] = -score[a] - v_[j];
      pred_[j] = f;
      state_[j] = 1;
      unscanned_.push_back(j);
    }
    int end = -1;
    double mu = 0.0;
    while (!unscanned_.empty()) {
      // Closest reached column (ties: the first reached).
      std::size_t best = 0;
      double dmin = d_[unscanned_[0]];
      for (std::size_t t = 1; t < unscanned_.size(); ++t)
        if (d_[unscanned_[t]] < dmin) dmin = d_[unscanned_[t]], best = t;
      const int j = unscanned_[best];
      mu = dmin;
      if (row_of_col_[j] < 0) {
        end = j;
        break;
      }
      unscanned_[best] = unscanned_.back();
      unscanned_.pop_back();
      state_[j] = 2;
      ready_.push_back(j);
      const int i = row_of_col_[j];
      const double h = -score[opt_of_row_[i]] - v_[j] - mu;
      for (const int a : cp_.row_opts[static_cast<std::size_t>(i)]) {
        const int k = cp_.col[a];
        if (state_[k] == 2) continue;
        const double dk = -score[a] - v_[k] - h;
        if (state_[k] == 0 || dk < d_[k]) {
          if (state_[k] == 0) unscanned_.push_back(k);
          state_[k] = 1;
          d_[k] = dk;
          pred_[k] = i;
        }
      }
    }
    for (const int j : unscanned_) state_[j] = 0;
    for (const int j : ready_) {
      state_[j] = 0;
      if (end >= 0) v_[j] += d_[j] - mu;
    }
    if (end < 0) continue;  // no augmenting path: the row stays unassigned (compact() reports it)
    for (int j = end;;) {
      const int i = pred_[j];
      row_of_col_[j] = i;
      const int prev = opt_of_row_[i] >= 0 ? cp_.col[opt_of_row_[i]] : -1;
      opt_of_row_[i] = cp_.id[MatchingProblem::index(n, i, j)];
      if (i == f) break;
      j = prev;
    }
  }
  for (int i = 0; i < n; ++i) ids[i] = opt_of_row_[i];
}

std::vector<int> to_assignment(const CompactProblem& cp, const std::vector<int>& ids) {
  std::vector<int> out(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) out[i] = cp.col[ids[i]];
  return out;
}

}  // namespace skelsym::detail
