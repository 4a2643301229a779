#pragma once
// A sparse LDLᵀ factorization whose numeric phase runs on several threads: the rows of
// disjoint subtrees of the elimination tree are independent, so each thread factors its own
// subtrees and the rows above them (their common ancestors) follow on one thread. Private: the
// Laplacian deformation's solver (laplacian.cpp).
//
// The algorithm is the up-looking LDLᵀ (Davis, "Direct Methods for Sparse Linear Systems",
// §4.7): row k of L is a sparse triangular solve over the etree reach of A's column k. Every
// row does the same operations in the same order whatever thread runs it, so the factor, and
// every solution, is bit for bit the same for any thread count. The order is AMD, as for
// Eigen's SimplicialLDLT (whose numeric phase is the same algorithm on one thread).

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace skelsym::detail {

class SubtreeLdlt {
 public:
  /// \brief Ordering and symbolic factorization of `A`'s pattern; `A` is symmetric with both
  /// triangles stored (compressed, column-major), its values unused. Splits the elimination
  /// tree for `threads` threads (resolve_threads: 0 = all hardware threads).
  /// \throw SolverError when the factor would have more than 2^31 − 1 entries.
  void analyze(const Eigen::SparseMatrix<double>& A, int threads);

  /// Numeric factorization of `A` (the analyzed pattern, in the same storage order: only
  /// its values are read). False when a pivot is zero or not finite (`A` not definite).
  bool factorize(const Eigen::SparseMatrix<double>& A);

  /// Solves A X = B for the last factorization; B has one column per right-hand side.
  [[nodiscard]] Eigen::MatrixXd solve(const Eigen::MatrixXd& B) const;

  [[nodiscard]] long factor_nonzeros() const { return Lp_.empty() ? 0 : Lp_.back(); }
  /// Threads the numeric phase runs on (1 when the tree has no subtrees worth splitting).
  [[nodiscard]] int threads_used() const { return static_cast<int>(rows_.size()); }

 private:
  // Factors `rows` (increasing) of L and D from A's values; `pattern` is the caller's
  // n-sized work stack (one per thread). False at a vanished or non-finite pivot.
  bool factor_rows(const std::vector<int>& rows, const double* values, std::vector<int>& pattern);

  int n_ = 0;
  std::vector<int> perm_;   // perm_[old] = new index
  std::vector<int> iperm_;  // iperm_[new] = old index
  // Upper triangle of the permuted matrix C = P A Pᵀ, by column (rows ≤ column), and for each
  // entry the position of its value in A's value array (read from there by each factorization).
  std::vector<int> Cp_, Ci_, Csrc_;
  std::vector<int> parent_;  // elimination tree (-1 at a root)
  std::vector<int> Lp_;      // column starts of L (strictly lower part, unit diagonal)
  // L's rows and values: written by the factorization before they are read, so not
  // initialized; in huge pages where the system offers them (their first touch then costs a
  // few page faults instead of one per 4 KiB: 34k at 100k vertices, 0.3 s on this VM).
  struct FreeDeleter {
    void operator()(void* p) const;
  };
  std::unique_ptr<int[], FreeDeleter> Li_;
  std::unique_ptr<double[], FreeDeleter> Lx_;
  std::vector<double> D_;
  std::vector<int> filled_;  // per column of L, entries written so far
  std::vector<double> Y_;    // dense work vector (entries of a row's reach only)
  std::vector<int> flag_;
  std::vector<std::vector<int>> rows_;  // per thread, the rows of its subtrees (increasing)
  std::vector<int> top_rows_;           // the rows above every thread's subtrees (increasing)
};

}  // namespace skelsym::detail
