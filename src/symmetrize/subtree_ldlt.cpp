#include "detail/subtree_ldlt.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <string>

#include <Eigen/OrderingMethods>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "../detail/parallel.h"
#include "skelsym/core/exceptions.h"

namespace skelsym::detail {
namespace {

// An uninitialized buffer of `bytes`, in transparent huge pages where the kernel offers them
// on request (Linux with THP in "madvise" mode, Debian's default); elsewhere plain memory.
void* large_buffer(std::size_t bytes) {
  constexpr std::size_t huge = std::size_t{2} << 20;
  bytes = std::max<std::size_t>(bytes, 1);
  if (bytes < huge) {
    void* p = std::malloc(bytes);
    if (!p) throw std::bad_alloc();
    return p;
  }
  const std::size_t rounded = (bytes + huge - 1) / huge * huge;
  void* p = std::aligned_alloc(huge, rounded);
  if (!p) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
  madvise(p, rounded, MADV_HUGEPAGE);  // advice only: ignored where unsupported
#endif
  return p;
}

// How the elimination tree is cut: subtrees handed to the threads (by LPT, heaviest first to
// the least loaded) and the nodes above them, factored after the threads join. Starting from
// the roots, the heaviest subtree's root moves up into the top set, again and again; the cut
// kept is the one whose estimated time is least, top + max(heaviest subtree, subtrees / threads)
// (LPT's lower bound, O(log n) a step). Work per column: the square of its count of entries
// (the updates the column takes part in).
struct TreeCut {
  std::vector<int> owner;  // per node: its thread, or -1 for the top set
  int threads = 1;
};

TreeCut cut_tree(const std::vector<int>& parent, const std::vector<int>& Lp, int threads) {
  const int n = static_cast<int>(parent.size());
  TreeCut cut;
  cut.owner.assign(static_cast<std::size_t>(n), 0);
  if (threads <= 1 || n < 2) return cut;
  std::vector<double> own(static_cast<std::size_t>(n)), below(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const double c = Lp[j + 1] - Lp[j] + 1.0;
    own[j] = below[j] = c * c;
  }
  // Parents have larger indices than their children.
  for (int j = 0; j < n; ++j)
    if (parent[j] >= 0) below[parent[j]] += below[j];
  std::vector<int> child_start(static_cast<std::size_t>(n) + 1, 0),
      children(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j)
    if (parent[j] >= 0) ++child_start[parent[j] + 1];
  for (int j = 0; j < n; ++j) child_start[j + 1] += child_start[j];
  {
    std::vector<int> next(child_start.begin(), child_start.end() - 1);
    for (int j = 0; j < n; ++j)
      if (parent[j] >= 0) children[next[parent[j]]++] = j;
  }
  // Max-heap of the current subtrees by work (ties: lower index first, for a fixed order).
  auto lighter = [&](int a, int b) {
    return below[a] < below[b] || (below[a] == below[b] && a > b);
  };
  std::vector<int> heap;
  double total = 0;
  for (int j = 0; j < n; ++j)
    if (parent[j] < 0) heap.push_back(j), total += below[j];
  std::make_heap(heap.begin(), heap.end(), lighter);
  double top = 0, best_time = total;
  long best_pops = 0;
  std::vector<int> popped;
  // Past a quarter of the work in the top set, any cut costs at least 0.625 of the total on two
  // threads (the ideal: 0.5); meshes' trees reach their best well before (camel: 7% on top,
  // 1.8× estimated on two threads).
  while (!heap.empty() && top < 0.25 * total) {
    const double rest = total - top;
    const double time = top + std::max(below[heap.front()], rest / threads);
    if (time < best_time) best_time = time, best_pops = static_cast<long>(popped.size());
    std::pop_heap(heap.begin(), heap.end(), lighter);
    const int h = heap.back();
    heap.pop_back();
    top += own[h];
    popped.push_back(h);
    for (int c = child_start[h]; c < child_start[h + 1]; ++c) {
      heap.push_back(children[c]);
      std::push_heap(heap.begin(), heap.end(), lighter);
    }
  }
  // Not worth a thread's start below a 10% gain.
  if (best_time > 0.9 * total) return cut;
  // The chosen cut again: its top set, its subtrees (heaviest first) dealt by LPT.
  std::vector<char> in_top(static_cast<std::size_t>(n), 0);
  for (long i = 0; i < best_pops; ++i) in_top[popped[static_cast<std::size_t>(i)]] = 1;
  std::vector<int> tasks;
  for (int j = 0; j < n; ++j)
    if (!in_top[j] && (parent[j] < 0 || in_top[parent[j]])) tasks.push_back(j);
  std::sort(tasks.begin(), tasks.end(), [&](int a, int b) { return lighter(b, a); });
  std::vector<double> load(static_cast<std::size_t>(threads), 0.0);
  std::vector<int> bin(static_cast<std::size_t>(n), -1);
  for (const int t : tasks) {
    const auto least = std::min_element(load.begin(), load.end()) - load.begin();
    load[least] += below[t];
    bin[t] = static_cast<int>(least);
  }
  // Top-down (a parent has a larger index than its children).
  for (int j = n - 1; j >= 0; --j) {
    if (in_top[j])
      cut.owner[j] = -1;
    else if (bin[j] >= 0)
      cut.owner[j] = bin[j];
    else
      cut.owner[j] = cut.owner[parent[j]];  // parent[j] ≥ 0: roots are tasks or in the top set
  }
  cut.threads = threads;
  return cut;
}

}  // namespace

void SubtreeLdlt::analyze(const Eigen::SparseMatrix<double>& A, int threads) {
  n_ = static_cast<int>(A.rows());
  const int n = n_;
  // AMD on A's own pattern (already symmetric).
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> P;
  {
    Eigen::SparseMatrix<double> work = A;  // the ordering overwrites its input
    Eigen::internal::minimum_degree_ordering(work, P);
  }
  // The ordering's indices list the elimination order: entry k is the old index eliminated
  // k-th (SimplicialLDLT takes them as its inverse permutation).
  iperm_.assign(P.indices().data(), P.indices().data() + n);
  perm_.assign(static_cast<std::size_t>(n), 0);
  for (int k = 0; k < n; ++k) perm_[iperm_[k]] = k;

  // The upper triangle of C = A permuted, by column, each entry remembering its source. A is
  // symmetric, so its column iperm_[a] is row a of C: walking a upwards fills every column
  // of C with its rows in increasing order (the reach is then walked in a fixed order).
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  Cp_.assign(static_cast<std::size_t>(n) + 1, 0);
  for (int j = 0; j < n; ++j)
    for (int p = outer[j]; p < outer[j + 1]; ++p)
      if (perm_[inner[p]] >= perm_[j]) ++Cp_[perm_[inner[p]] + 1];
  for (int k = 0; k < n; ++k) Cp_[k + 1] += Cp_[k];
  Ci_.assign(static_cast<std::size_t>(Cp_[n]), 0);
  Csrc_.assign(Ci_.size(), 0);
  std::vector<int> next(Cp_.begin(), Cp_.end() - 1);
  for (int a = 0; a < n; ++a) {
    const int j = iperm_[a];
    for (int p = outer[j]; p < outer[j + 1]; ++p) {
      const int b = perm_[inner[p]];
      if (b < a) continue;
      Ci_[next[b]] = a;
      Csrc_[next[b]++] = p;
    }
  }

  // Elimination tree and column counts (each row's reach, marked with the row).
  parent_.assign(static_cast<std::size_t>(n), -1);
  flag_.assign(static_cast<std::size_t>(n), -1);
  std::vector<int> nz(static_cast<std::size_t>(n), 0);
  for (int k = 0; k < n; ++k) {
    flag_[k] = k;
    for (int p = Cp_[k]; p < Cp_[k + 1]; ++p) {
      for (int i = Ci_[p]; flag_[i] != k; i = parent_[i]) {
        if (parent_[i] == -1) parent_[i] = k;
        ++nz[i];
        flag_[i] = k;
      }
    }
  }
  // L's entries are indexed by int, like A's (Eigen's default storage index).
  long long entries = 0;
  for (int k = 0; k < n; ++k) entries += nz[k];
  if (entries > std::numeric_limits<int>::max())
    throw SolverError("laplacian_deform: the factor would have " + std::to_string(entries) +
                      " entries, more than this solver indexes; build skelsym with CHOLMOD for "
                      "meshes this large");
  Lp_.assign(static_cast<std::size_t>(n) + 1, 0);
  for (int k = 0; k < n; ++k) Lp_[k + 1] = Lp_[k] + nz[k];
  Li_.reset(static_cast<int*>(large_buffer(sizeof(int) * static_cast<std::size_t>(Lp_[n]))));
  Lx_.reset(static_cast<double*>(large_buffer(sizeof(double) * static_cast<std::size_t>(Lp_[n]))));
  D_.assign(static_cast<std::size_t>(n), 0.0);
  filled_.assign(static_cast<std::size_t>(n), 0);
  Y_.assign(static_cast<std::size_t>(n), 0.0);

  const TreeCut cut = cut_tree(parent_, Lp_, resolve_threads(threads));
  rows_.assign(static_cast<std::size_t>(cut.threads), {});
  top_rows_.clear();
  for (int k = 0; k < n; ++k) {
    if (cut.owner[k] < 0)
      top_rows_.push_back(k);
    else
      rows_[static_cast<std::size_t>(cut.owner[k])].push_back(k);
  }
}

void SubtreeLdlt::FreeDeleter::operator()(void* p) const { std::free(p); }

bool SubtreeLdlt::factor_rows(const std::vector<int>& rows, const double* values,
                              std::vector<int>& pattern) {
  // The reach of row k holds descendants of k only, and the rows written into their columns
  // so far too: two threads' subtrees share no entry of Y, flag, L or D.
  const int n = n_;
  for (const int k : rows) {
    int top = n;
    flag_[k] = k;
    for (int p = Cp_[k]; p < Cp_[k + 1]; ++p) {
      int i = Ci_[p];
      Y_[i] += values[Csrc_[p]];
      int len = 0;
      for (; flag_[i] != k; i = parent_[i]) pattern[len++] = i, flag_[i] = k;
      while (len > 0) pattern[--top] = pattern[--len];
    }
    double d = Y_[k];
    Y_[k] = 0.0;
    for (; top < n; ++top) {
      const int i = pattern[top];
      const double yi = Y_[i];
      Y_[i] = 0.0;
      const int end = Lp_[i] + filled_[i];
      for (int p = Lp_[i]; p < end; ++p) Y_[Li_[p]] -= Lx_[p] * yi;
      const double l = yi / D_[i];
      d -= l * yi;
      Li_[end] = k;
      Lx_[end] = l;
      ++filled_[i];
    }
    if (d == 0.0 || !std::isfinite(d)) return false;
    D_[k] = d;
  }
  return true;
}

bool SubtreeLdlt::factorize(const Eigen::SparseMatrix<double>& A) {
  const double* values = A.valuePtr();
  std::fill(filled_.begin(), filled_.end(), 0);
  std::fill(flag_.begin(), flag_.end(), -1);
  std::fill(Y_.begin(), Y_.end(), 0.0);
  std::vector<char> ok(rows_.size(), 1);
  std::vector<std::vector<int>> patterns(rows_.size(),
                                         std::vector<int>(static_cast<std::size_t>(n_)));
  // One item per thread's rows; the exceptions are none (allocations happen above).
  parallel_for(rows_.size(), static_cast<int>(rows_.size()),
               [&](std::size_t t) { ok[t] = factor_rows(rows_[t], values, patterns[t]) ? 1 : 0; });
  if (std::find(ok.begin(), ok.end(), 0) != ok.end()) return false;
  return factor_rows(top_rows_, values, patterns[0]);
}

namespace {

// L D Lᵀ x = b in place for the right-hand sides stored row by row (M of them side by side;
// M fixed at compile time for the common case of x, y, z).
template <int M>
void solve_in_place(int n, long m_runtime, const std::vector<int>& Lp, const int* Li,
                    const double* Lx, const std::vector<double>& D, double* X) {
  const long m = M > 0 ? M : m_runtime;
  for (int j = 0; j < n; ++j) {
    const double* xj = X + j * m;
    for (int p = Lp[j]; p < Lp[j + 1]; ++p) {
      double* xi = X + static_cast<long>(Li[p]) * m;
      for (long c = 0; c < m; ++c) xi[c] -= Lx[p] * xj[c];
    }
  }
  for (int j = 0; j < n; ++j)
    for (long c = 0; c < m; ++c) X[j * m + c] /= D[j];
  for (int j = n - 1; j >= 0; --j) {
    double* xj = X + j * m;
    for (int p = Lp[j]; p < Lp[j + 1]; ++p) {
      const double* xi = X + static_cast<long>(Li[p]) * m;
      for (long c = 0; c < m; ++c) xj[c] -= Lx[p] * xi[c];
    }
  }
}

}  // namespace

Eigen::MatrixXd SubtreeLdlt::solve(const Eigen::MatrixXd& B) const {
  const int n = n_;
  const long m = B.cols();
  // Work copy in the elimination order, the right-hand sides of one row side by side.
  std::vector<double> X(static_cast<std::size_t>(n * m));
  for (int k = 0; k < n; ++k)
    for (long c = 0; c < m; ++c) X[k * m + c] = B(iperm_[k], c);
  if (m == 3)
    solve_in_place<3>(n, m, Lp_, Li_.get(), Lx_.get(), D_, X.data());
  else
    solve_in_place<0>(n, m, Lp_, Li_.get(), Lx_.get(), D_, X.data());
  Eigen::MatrixXd out(n, m);
  for (int k = 0; k < n; ++k)
    for (long c = 0; c < m; ++c) out(iperm_[k], c) = X[k * m + c];
  return out;
}

}  // namespace skelsym::detail
