#include "skelsym/symmetrize/laplacian.h"

#include <algorithm>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>

#include "skelsym/core/exceptions.h"
#include "skelsym/core/stopwatch.h"

#ifdef SKELSYM_HAVE_CHOLMOD
#include <Eigen/CholmodSupport>
// OpenBLAS's thread control, if OpenBLAS is the BLAS that CHOLMOD was loaded with (a weak
// reference: null under another BLAS).
extern "C" void openblas_set_num_threads(int) __attribute__((weak));
extern "C" int openblas_get_num_threads() __attribute__((weak));
#endif

namespace skelsym {
namespace {

// Approximate minimum degree ordering of a matrix whose pattern is already symmetric, as
// SimplicialLDLT hands it over (the full matrix expanded from one triangle). Eigen's
// AMDOrdering first forms the pattern of A + Aᵀ, which is then A's own pattern: AMD reads
// only the pattern, so skipping that step gives the same permutation. It took about a third of
// the deformation stage (perf, man.off).
struct SymmetricPatternAmd {
  using PermutationType = Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int>;
  template <typename MatrixType>
  void operator()(const MatrixType& symmetric, PermutationType& perm) {
    Eigen::SparseMatrix<double, Eigen::ColMajor, int> work = symmetric;  // AMD overwrites its input
    Eigen::internal::minimum_degree_ordering(work, perm);
  }
};

#ifdef SKELSYM_HAVE_CHOLMOD
// CHOLMOD's supernodal Cholesky with AMD ordering only (its default also tries METIS on
// denser factors, which costs more analysis than it saves here).
struct AmdSupernodal : Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> {
  AmdSupernodal() {
    cholmod().nmethods = 1;
    cholmod().method[0].ordering = CHOLMOD_AMD;
  }
};

// The supernodal factor pays off only on large meshes and with an optimized BLAS: under
// OpenBLAS (one thread) it factors ΔᵀΔ + W 1.4 times faster than SimplicialLDLT at 104k
// vertices and 5 times at 416k, but 1.3–1.8 times slower at 10k–70k, and under the
// reference BLAS it is slower (docs/benchmarks.md).
bool use_cholmod() { return openblas_set_num_threads != nullptr && openblas_get_num_threads != nullptr; }

// OpenBLAS on one thread while it serves the factorization: its results depend on the thread
// count, and the output must not depend on the machine's. The caller's setting comes back
// afterwards, so that a program linking skelsym keeps its own BLAS threads.
class OneBlasThread {
 public:
  OneBlasThread() : before_(openblas_get_num_threads()) { openblas_set_num_threads(1); }
  ~OneBlasThread() { openblas_set_num_threads(before_); }
  OneBlasThread(const OneBlasThread&) = delete;
  OneBlasThread& operator=(const OneBlasThread&) = delete;

 private:
  int before_;
};
#endif

}  // namespace

Eigen::SparseMatrix<double> cotangent_laplacian(const MatX3d& V, const MatX3i& F) {
  const int n = static_cast<int>(V.rows());
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<std::size_t>(F.rows()) * 12);
  for (int f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= n) throw InvalidInput("cotangent_laplacian: face index out of range");
    for (int k = 0; k < 3; ++k) {
      // The angle at corner k is opposite edge (i, j).
      const int o = F(f, k), i = F(f, (k + 1) % 3), j = F(f, (k + 2) % 3);
      const Vec3 a = (V.row(i) - V.row(o)).transpose(), b = (V.row(j) - V.row(o)).transpose();
      const double cross = a.cross(b).norm();
      const double cot = std::clamp(cross > 0 ? a.dot(b) / cross : 1e3, -1e3, 1e3);
      const double w = 0.5 * cot;
      t.emplace_back(i, j, w);
      t.emplace_back(j, i, w);
      t.emplace_back(i, i, -w);
      t.emplace_back(j, j, -w);
    }
  }
  Eigen::SparseMatrix<double> L(n, n);
  L.setFromTriplets(t.begin(), t.end());
  return L;
}

MatX3d laplacian_deform(const MatX3d& V, const MatX3i& F, const MatX3d& targets, const Eigen::VectorXd& weights,
                        const LaplacianOptions& opt, LaplacianStats* stats) {
  const long n = V.rows();
  if (targets.rows() != n || weights.size() != n)
    throw InvalidInput("laplacian_deform: targets and weights must have one row per vertex");
  if ((weights.array() < 0).any() || !weights.allFinite() || !targets.allFinite())
    throw InvalidInput("laplacian_deform: weights must be finite and non-negative, targets finite");
  Stopwatch clock;
  const Eigen::SparseMatrix<double> D = cotangent_laplacian(V, F);
  const Eigen::MatrixXd delta = D * Eigen::MatrixXd(V);  // Laplacian coordinates of V
  // Δ is symmetric (each weight is inserted at (i, j) and (j, i)), so ΔᵀΔ = ΔΔ and Δᵀx = Δx;
  // the column-major product skips the transposed copy Eigen makes for Δᵀ (measured 2-3x
  // faster, same values).
  Eigen::SparseMatrix<double> A = D * D;
  Eigen::VectorXd w = weights.array() + opt.regularization;
  for (long i = 0; i < n; ++i) A.coeffRef(i, i) += w[i];
  A.makeCompressed();
  const Eigen::MatrixXd rhs = opt.w_L * (D * delta) + w.asDiagonal() * Eigen::MatrixXd(targets);
  double factor_seconds = 0.0;
  const char* solver_name = "eigen-simplicial-ldlt";
  // Factors A, then solves for x, y, z; an empty result when either step fails.
  auto solve_with = [&](auto& solver) {
    solver.compute(A);
    if (solver.info() != Eigen::Success) return Eigen::MatrixXd();
    factor_seconds = clock.seconds();
    clock.restart();
    Eigen::MatrixXd X = solver.solve(rhs);
    if (solver.info() != Eigen::Success || !X.allFinite()) return Eigen::MatrixXd();
    return X;
  };
  Eigen::MatrixXd X;
#ifdef SKELSYM_HAVE_CHOLMOD
  // A plain Cholesky needs every pivot positive; where rounding makes one vanish (large free
  // regions carry only the 1e-8 regularization), LDLᵀ below takes over.
  if ((opt.solver == LaplacianSolver::Supernodal || (opt.solver == LaplacianSolver::Auto && n >= opt.supernodal_above_vertices)) &&
      use_cholmod()) {
    const OneBlasThread one_thread;
    AmdSupernodal solver;
    X = solve_with(solver);
    if (X.size() != 0) solver_name = "cholmod-supernodal";
  }
#endif
  if (X.size() == 0) {
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, SymmetricPatternAmd> solver;
    X = solve_with(solver);
    if (X.size() == 0) throw SolverError("laplacian_deform: factorization or solve failed");
  }
  if (stats) *stats = {factor_seconds, clock.seconds(), A.nonZeros(), solver_name};
  return X;
}

}  // namespace skelsym
