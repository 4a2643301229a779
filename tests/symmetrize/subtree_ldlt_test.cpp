// The deformation's own sparse LDLᵀ (private: src/symmetrize/detail/subtree_ldlt.h), against
// Eigen's SimplicialLDLT on the matrix the deformation factors, ΔᵀΔ + W: the same fill, the
// same solution up to rounding, and the same bits on any number of threads.
#include <catch2/catch.hpp>

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>

#include "../../src/symmetrize/detail/subtree_ldlt.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/symmetrize/laplacian.h"
#include "support/data_paths.h"

using namespace skelsym;

namespace {

// ΔᵀΔ + W of a real mesh, W zero on every 5th vertex (free vertices, as the deformation has).
Eigen::SparseMatrix<double> normal_matrix(const std::string& file) {
  const SurfaceMesh mesh = read_mesh(skelsym::test::shared_data(file));
  const Eigen::SparseMatrix<double> D = cotangent_laplacian(mesh.V, mesh.F);
  Eigen::SparseMatrix<double> A = D * D;
  for (long i = 0; i < A.rows(); ++i) A.coeffRef(i, i) += (i % 5 == 0 ? 0.0 : 0.7) + 1e-8;
  A.makeCompressed();
  return A;
}

// Eigen's AMD on a pattern that is already symmetric (as the deformation's solver orders it).
struct Amd {
  using PermutationType = Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int>;
  template <class M>
  void operator()(const M& symmetric, PermutationType& perm) {
    Eigen::SparseMatrix<double> work = symmetric;
    Eigen::internal::minimum_degree_ordering(work, perm);
  }
};

}  // namespace

TEST_CASE("the subtree LDLT solves the deformation's system as Eigen's SimplicialLDLT does",
          "[symmetrize][laplacian]") {
  for (const char* file : {"meshes/cgal/camel.off", "meshes/cgal/homer.off"}) {
    INFO(file);
    const Eigen::SparseMatrix<double> A = normal_matrix(file);
    const Eigen::MatrixXd B = Eigen::MatrixXd::Random(A.rows(), 3);
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Amd> eigen(A);
    REQUIRE(eigen.info() == Eigen::Success);
    const Eigen::MatrixXd Xe = eigen.solve(B);
    detail::SubtreeLdlt ours;
    ours.analyze(A, 1);
    REQUIRE(ours.factorize(A));
    const Eigen::MatrixXd X = ours.solve(B);
    // The same AMD order, so the same fill (Eigen's L stores its unit diagonal too).
    const Eigen::SparseMatrix<double> Le = eigen.matrixL();
    CHECK(ours.factor_nonzeros() == Le.nonZeros() - A.rows());
    CHECK((A * X - B).norm() <= 1e-10 * B.norm());
    CHECK((X - Xe).norm() <= 1e-10 * Xe.norm());
    // One right-hand side alone gives that column's solution.
    const Eigen::MatrixXd x1 = ours.solve(B.col(1));
    CHECK((x1.col(0) - X.col(1)).norm() <= 1e-12 * X.col(1).norm());
  }
}

TEST_CASE("the subtree LDLT gives the same bits on one, two and three threads",
          "[symmetrize][laplacian]") {
  const Eigen::SparseMatrix<double> A = normal_matrix("meshes/cgal/camel.off");
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(A.rows(), 3);
  detail::SubtreeLdlt one;
  one.analyze(A, 1);
  REQUIRE(one.factorize(A));
  const Eigen::MatrixXd X1 = one.solve(B);
  CHECK(one.threads_used() == 1);
  for (const int threads : {2, 3}) {
    detail::SubtreeLdlt many;
    many.analyze(A, threads);
    // The tree is split (camel's elimination tree has large disjoint subtrees), so the rows
    // really run on several threads here.
    CHECK(many.threads_used() == threads);
    REQUIRE(many.factorize(A));
    CHECK(many.solve(B) == X1);
    // Factoring again (new values, same pattern) starts from a clean state.
    REQUIRE(many.factorize(A));
    CHECK(many.solve(B) == X1);
  }
}

TEST_CASE("the subtree LDLT reports a vanished pivot", "[symmetrize][laplacian]") {
  // ΔᵀΔ of a closed mesh without constraints is singular, and a vertex row left empty makes
  // its pivot exactly zero.
  Eigen::SparseMatrix<double> A = normal_matrix("meshes/cgal/homer.off");
  for (int k = 0; k < A.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, k); it; ++it)
      if (it.row() == 7 || it.col() == 7) it.valueRef() = 0.0;
  detail::SubtreeLdlt ldlt;
  ldlt.analyze(A, 2);
  CHECK_FALSE(ldlt.factorize(A));
}
