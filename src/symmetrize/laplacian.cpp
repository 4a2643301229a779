#include "skelsym/symmetrize/laplacian.h"

#include <algorithm>
#include <vector>

#include <Eigen/Geometry>

#include "detail/sparse_square.h"
#include "detail/subtree_ldlt.h"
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
      if (F(f, k) < 0 || F(f, k) >= n)
        throw InvalidInput("cotangent_laplacian: face index out of range");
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

namespace detail {

Eigen::SparseMatrix<double> symmetric_square(const Eigen::SparseMatrix<double>& D) {
  const int n = static_cast<int>(D.cols());
  const int* outer = D.outerIndexPtr();
  const int* inner = D.innerIndexPtr();
  const double* value = D.valuePtr();
  std::vector<int> start(static_cast<std::size_t>(n) + 1, 0), rows;
  std::vector<double> values;
  rows.reserve(3 * static_cast<std::size_t>(D.nonZeros()));
  values.reserve(rows.capacity());
  std::vector<double> sum(static_cast<std::size_t>(n));
  std::vector<int> seen_in(static_cast<std::size_t>(n), -1), pattern;
  for (int j = 0; j < n; ++j) {
    pattern.clear();
    for (int p = outer[j]; p < outer[j + 1]; ++p) {
      const int k = inner[p];
      const double y = value[p];
      for (int q = outer[k]; q < outer[k + 1]; ++q) {
        const auto i = static_cast<std::size_t>(inner[q]);
        if (seen_in[i] != j) {
          seen_in[i] = j, sum[i] = value[q] * y;
          pattern.push_back(inner[q]);
        } else {
          sum[i] += value[q] * y;
        }
      }
    }
    std::sort(pattern.begin(), pattern.end());
    for (const int i : pattern)
      rows.push_back(i), values.push_back(sum[static_cast<std::size_t>(i)]);
    start[static_cast<std::size_t>(j) + 1] = static_cast<int>(rows.size());
  }
  Eigen::SparseMatrix<double> A(n, n);
  A.resizeNonZeros(static_cast<Eigen::Index>(rows.size()));
  std::copy(start.begin(), start.end(), A.outerIndexPtr());
  std::copy(rows.begin(), rows.end(), A.innerIndexPtr());
  std::copy(values.begin(), values.end(), A.valuePtr());
  return A;
}

}  // namespace detail

struct LaplacianDeformer::Impl {
  LaplacianOptions opt;
  long n = 0;
  Eigen::MatrixXd DL;  // w_L·Δᵀ·L = w_L·ΔΔV, the shape's part of the right-hand side
  Eigen::SparseMatrix<double> A;  // ΔᵀΔ with every diagonal entry present; weights added per solve
  std::vector<double> diagonal;   // ΔᵀΔ's diagonal
  std::vector<double*> diagonal_slot;
  double prepare_seconds = 0.0;
  bool supernodal = false;
  detail::SubtreeLdlt simplicial;
  bool simplicial_analyzed = false;
#ifdef SKELSYM_HAVE_CHOLMOD
  std::unique_ptr<AmdSupernodal> cholmod_solver;
#endif
};

LaplacianDeformer::LaplacianDeformer(const MatX3d& V, const MatX3i& F, const LaplacianOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  Stopwatch clock;
  m.opt = options;
  m.n = V.rows();
  const Eigen::SparseMatrix<double> D = cotangent_laplacian(V, F);
  const Eigen::MatrixXd delta = D * Eigen::MatrixXd(V);  // Laplacian coordinates L of V
  // Δ is symmetric (each weight is inserted at (i, j) and (j, i)), so ΔᵀΔ = ΔΔ and Δᵀx = Δx;
  // the column-major product skips the transposed copy Eigen makes for Δᵀ (measured 2-3x
  // faster, same values).
  m.DL = m.opt.w_L * (D * delta);
  m.A = detail::symmetric_square(D);
  // Every diagonal entry exists before the pattern is analysed (a vertex without faces has
  // none in ΔΔ); deform() then writes ΔΔ_ii + (W_i + regularization) into them, the sum
  // laplacian_deform always formed.
  for (long i = 0; i < m.n; ++i) m.A.coeffRef(i, i) += 0.0;
  m.A.makeCompressed();
  m.diagonal.resize(static_cast<std::size_t>(m.n));
  m.diagonal_slot.resize(static_cast<std::size_t>(m.n));
  for (long i = 0; i < m.n; ++i) {
    double& slot = m.A.coeffRef(i, i);
    m.diagonal[static_cast<std::size_t>(i)] = slot;
    m.diagonal_slot[static_cast<std::size_t>(i)] = &slot;
  }
#ifdef SKELSYM_HAVE_CHOLMOD
  // A plain Cholesky needs every pivot positive; where rounding makes one vanish (large free
  // regions carry only the 1e-8 regularization), LDLᵀ takes over in deform().
  if ((m.opt.solver == LaplacianSolver::Supernodal ||
       (m.opt.solver == LaplacianSolver::Auto && m.n >= m.opt.supernodal_above_vertices)) &&
      use_cholmod()) {
    const OneBlasThread one_thread;
    m.cholmod_solver = std::make_unique<AmdSupernodal>();
    m.cholmod_solver->analyzePattern(m.A);
    m.supernodal = m.cholmod_solver->info() == Eigen::Success;
    if (!m.supernodal) m.cholmod_solver.reset();
  }
#endif
  if (!m.supernodal) {
    m.simplicial.analyze(m.A, m.opt.threads);
    m.simplicial_analyzed = true;
  }
  m.prepare_seconds = clock.seconds();
}

LaplacianDeformer::~LaplacianDeformer() = default;
LaplacianDeformer::LaplacianDeformer(LaplacianDeformer&&) noexcept = default;
LaplacianDeformer& LaplacianDeformer::operator=(LaplacianDeformer&&) noexcept = default;

MatX3d LaplacianDeformer::deform(const MatX3d& targets, const Eigen::VectorXd& weights, LaplacianStats* stats) {
  Impl& m = *impl_;
  const long n = m.n;
  if (targets.rows() != n || weights.size() != n)
    throw InvalidInput("laplacian_deform: targets and weights must have one row per vertex");
  if ((weights.array() < 0).any() || !weights.allFinite() || !targets.allFinite())
    throw InvalidInput("laplacian_deform: weights must be finite and non-negative, targets finite");
  Stopwatch clock;
  const Eigen::VectorXd w = weights.array() + m.opt.regularization;
  for (long i = 0; i < n; ++i) *m.diagonal_slot[static_cast<std::size_t>(i)] = m.diagonal[static_cast<std::size_t>(i)] + w[i];
  const Eigen::MatrixXd rhs = m.DL + w.asDiagonal() * Eigen::MatrixXd(targets);
  double factor_seconds = 0.0;
  const char* solver_name = "subtree-ldlt";
  Eigen::MatrixXd X;
#ifdef SKELSYM_HAVE_CHOLMOD
  if (m.supernodal) {
    const OneBlasThread one_thread;
    m.cholmod_solver->factorize(m.A);
    if (m.cholmod_solver->info() == Eigen::Success) {
      factor_seconds = clock.seconds();
      clock.restart();
      X = m.cholmod_solver->solve(rhs);
      if (m.cholmod_solver->info() != Eigen::Success || !X.allFinite()) X.resize(0, 0);
    }
    if (X.size() != 0) solver_name = "cholmod-supernodal";
  }
#endif
  if (X.size() == 0) {
    if (!m.simplicial_analyzed) {
      m.simplicial.analyze(m.A, m.opt.threads);
      m.simplicial_analyzed = true;
    }
    if (!m.simplicial.factorize(m.A))
      throw SolverError("laplacian_deform: factorization failed (a pivot vanished)");
    factor_seconds = clock.seconds();
    clock.restart();
    X = m.simplicial.solve(rhs);
    if (!X.allFinite()) throw SolverError("laplacian_deform: the solve produced non-finite values");
  }
  if (stats) *stats = {m.prepare_seconds, factor_seconds, clock.seconds(), m.A.nonZeros(), solver_name};
  return X;
}

MatX3d laplacian_deform(const MatX3d& V, const MatX3i& F, const MatX3d& targets, const Eigen::VectorXd& weights,
                        const LaplacianOptions& opt, LaplacianStats* stats) {
  if (targets.rows() != V.rows() || weights.size() != V.rows())
    throw InvalidInput("laplacian_deform: targets and weights must have one row per vertex");
  LaplacianDeformer deformer(V, F, opt);
  return deformer.deform(targets, weights, stats);
}

}  // namespace skelsym
