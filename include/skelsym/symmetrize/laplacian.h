#pragma once
/// \file
/// Detail-preserving Laplacian deformation under soft positional constraints (SIS Eq. 4,
/// after Sorkine et al. 2004): argmin_V ‖ΔV − w_L·L‖² + Σ_i W_i ‖v_i − p_i‖², with Δ the
/// cotangent (curvature-flow) Laplacian. The system is factored once and solved for x, y, z.

#include <memory>

#include <Eigen/SparseCore>

#include "skelsym/core/types.h"

namespace skelsym {

/// The cotangent Laplacian Δ (#V by #V): (ΔV)_i = Σ_j ½(cot α_ij + cot β_ij)(v_j − v_i).
/// Symmetric, negative semi-definite, rows sum to zero. Cotangents are clamped to
/// [−1e3, 1e3] so that a degenerate triangle cannot produce an infinite weight.
/// \throw InvalidInput on an out-of-range index.
Eigen::SparseMatrix<double> cotangent_laplacian(const MatX3d& V, const MatX3i& F);

/// Sparse Cholesky used by `laplacian_deform`.
enum class LaplacianSolver {
  Auto,  ///< Supernodal from `supernodal_above_vertices` vertices on, else Simplicial
  /// skelsym's LDLᵀ (AMD ordering, the algorithm of Eigen's SimplicialLDLT): the rows of
  /// disjoint subtrees of the elimination tree are factored on `threads` threads, with the
  /// same result for any thread count
  Simplicial,
  /// CHOLMOD's supernodal Cholesky (AMD ordering), when skelsym was built with CHOLMOD and
  /// OpenBLAS is the BLAS it runs on; else, or if a pivot vanishes, Simplicial.
  Supernodal,
};

/// Parameters of `laplacian_deform`.
struct LaplacianOptions {
  double w_L = 0.6;  ///< SIS §5.2: weight of the Laplacian coordinates (1 keeps all detail)
  /// Added to every constraint weight, so that vertices without a constraint still keep the
  /// system definite; small enough not to pull them.
  double regularization = 1e-8;
  /// Which factorization. Both give the same solution up to rounding (measured: 1e-11 of
  /// the model's size), so outputs can differ in the last bits between builds.
  LaplacianSolver solver = LaplacianSolver::Auto;
  /// Auto's switch: measured on this machine against Eigen's SimplicialLDLT, the supernodal
  /// factor is 1.3–1.8 times slower at 10k–70k vertices and 1.4 / 5 times faster at 104k /
  /// 416k; against the Simplicial LDLᵀ on two threads, the whole symmetrization at 104k is
  /// still 1.1–1.2 times faster with it (docs/benchmarks.md).
  long supernodal_above_vertices = 80000;
  /// Threads of the Simplicial factorization (0 = all hardware threads); the result does not
  /// depend on it.
  int threads = 0;
};

/// What the solve took.
struct LaplacianStats {
  double prepare_seconds = 0.0;  ///< Δ, ΔᵀΔ and the symbolic factorization (LaplacianDeformer's constructor)
  double factor_seconds = 0.0, solve_seconds = 0.0;
  long nonzeros = 0;  ///< of the normal matrix ΔᵀΔ + diag(W)
  const char* solver = "";  ///< "cholmod-supernodal" or "subtree-ldlt"
};

/// Solves SIS Eq. 4 with Δ and L = Δ·V taken on `V` itself.
/// \param V       #V by 3 the shape whose details are kept (M_S)
/// \param targets #V by 3 constraint positions p_i
/// \param weights #V constraint weights W_i ≥ 0 (0 = free)
/// \throw InvalidInput on size mismatch or negative weights; SolverError if factoring fails.
MatX3d laplacian_deform(const MatX3d& V, const MatX3i& F, const MatX3d& targets, const Eigen::VectorXd& weights,
                        const LaplacianOptions& options = {}, LaplacianStats* stats = nullptr);

/// `laplacian_deform` in two steps. What depends on the shape alone (Δ, ΔᵀΔ, the Laplacian part
/// of the right-hand side ΔᵀL, the ordering and the symbolic factorization, about a third of the
/// work) is prepared by the constructor, so that a caller can run it while it computes the
/// constraints; `deform` adds the weights, factors numerically and solves. The result is the same
/// as laplacian_deform's, bit for bit.
class LaplacianDeformer {
 public:
  /// \throw InvalidInput on an out-of-range face index.
  LaplacianDeformer(const MatX3d& V, const MatX3i& F, const LaplacianOptions& options = {});
  ~LaplacianDeformer();
  LaplacianDeformer(LaplacianDeformer&&) noexcept;
  LaplacianDeformer& operator=(LaplacianDeformer&&) noexcept;
  /// \throw InvalidInput on size mismatch or negative weights; SolverError if factoring fails.
  [[nodiscard]] MatX3d deform(const MatX3d& targets, const Eigen::VectorXd& weights, LaplacianStats* stats = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skelsym
