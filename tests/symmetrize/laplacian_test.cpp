// Laplacian deformation (SIS Eq. 4): what the solve must give whichever sparse Cholesky runs it.
#include <catch2/catch.hpp>

#include <string>

#include "skelsym/core/exceptions.h"
#include "skelsym/core/normalization.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/symmetrize/laplacian.h"
#include "support/data_paths.h"

using namespace skelsym;

// OpenBLAS's thread control when OpenBLAS is loaded (through CHOLMOD); null otherwise.
extern "C" void openblas_set_num_threads(int) __attribute__((weak));
extern "C" int openblas_get_num_threads() __attribute__((weak));

namespace {

// Targets: the mesh moved by a smooth wave, constrained on two of every three vertices.
struct Problem {
  SurfaceMesh mesh;
  MatX3d targets;
  Eigen::VectorXd weights;
};

Problem wave(const std::string& file) {
  Problem p;
  p.mesh = read_mesh(skelsym::test::shared_data(file));
  const double d = bounding_box_diagonal(p.mesh.V);
  p.targets = p.mesh.V;
  p.weights = Eigen::VectorXd::Constant(p.mesh.num_vertices(), 0.5);
  for (int i = 0; i < p.mesh.num_vertices(); ++i) {
    p.targets(i, 0) += 0.02 * d * std::sin(7.0 * p.mesh.V(i, 1) / d);
    if (i % 3 == 0) p.weights[i] = 0.0;
  }
  return p;
}

}  // namespace

TEST_CASE("the supernodal and the simplicial factorization give the same deformation", "[symmetrize][laplacian]") {
  const Problem p = wave("meshes/cgal/homer.off");
  LaplacianOptions simplicial, supernodal;
  simplicial.solver = LaplacianSolver::Simplicial;
  supernodal.solver = LaplacianSolver::Supernodal;
  LaplacianStats s0, s1;
  const MatX3d X0 = laplacian_deform(p.mesh.V, p.mesh.F, p.targets, p.weights, simplicial, &s0);
  const MatX3d X1 = laplacian_deform(p.mesh.V, p.mesh.F, p.targets, p.weights, supernodal, &s1);
  CHECK(std::string(s0.solver) == "subtree-ldlt");
  // Supernodal falls back to the simplicial factor without CHOLMOD or OpenBLAS (a build
  // option), so either name is right; CI's build has both.
  const std::string used = s1.solver;
  CHECK((used == "cholmod-supernodal" || used == "subtree-ldlt"));
  WARN("supernodal request solved by " << used);
  const double d = bounding_box_diagonal(p.mesh.V);
  CHECK((X0 - X1).cwiseAbs().maxCoeff() <= 1e-9 * d);
  // The solve moved the shape towards the targets (so agreeing is not trivial).
  CHECK((X0 - p.mesh.V).cwiseAbs().maxCoeff() >= 0.005 * d);
  // The same call twice gives the same bits.
  const MatX3d X2 = laplacian_deform(p.mesh.V, p.mesh.F, p.targets, p.weights, supernodal);
  CHECK(X2 == X1);
}

TEST_CASE("Auto switches to the supernodal factorization only on large meshes", "[symmetrize][laplacian]") {
  const Problem p = wave("meshes/cgal/homer.off");
  LaplacianOptions o;  // Auto
  LaplacianStats small, large;
  laplacian_deform(p.mesh.V, p.mesh.F, p.targets, p.weights, o, &small);
  CHECK(std::string(small.solver) == "subtree-ldlt");  // 4930 vertices, below the switch
  o.supernodal_above_vertices = 1000;
  const MatX3d X = laplacian_deform(p.mesh.V, p.mesh.F, p.targets, p.weights, o, &large);
  LaplacianOptions forced;
  forced.solver = LaplacianSolver::Supernodal;
  LaplacianStats f;
  const MatX3d Y = laplacian_deform(p.mesh.V, p.mesh.F, p.targets, p.weights, forced, &f);
  CHECK(std::string(large.solver) == std::string(f.solver));
  CHECK(X == Y);
}

TEST_CASE("the supernodal solve leaves the caller's BLAS thread count as it was", "[symmetrize][laplacian]") {
  if (openblas_set_num_threads == nullptr || openblas_get_num_threads == nullptr) {
    WARN("OpenBLAS is not loaded: nothing to check");
    return;
  }
  const Problem p = wave("meshes/cgal/homer.off");
  LaplacianOptions o;
  o.solver = LaplacianSolver::Supernodal;
  const int before = openblas_get_num_threads();
  openblas_set_num_threads(2);
  LaplacianStats s;
  const MatX3d X = laplacian_deform(p.mesh.V, p.mesh.F, p.targets, p.weights, o, &s);
  CHECK(openblas_get_num_threads() == 2);
  // ... and the result does not depend on it (the solve runs on one thread).
  openblas_set_num_threads(1);
  CHECK(laplacian_deform(p.mesh.V, p.mesh.F, p.targets, p.weights, o) == X);
  openblas_set_num_threads(before);
}

TEST_CASE("a prepared deformer gives laplacian_deform's result for every set of constraints", "[symmetrize][laplacian]") {
  // LaplacianDeformer prepares Δ and the symbolic factorization once; each deform() adds its
  // own weights. Two constraint sets on one deformer, both solvers: bit for bit the one-call
  // result, and the second solve is not the first one's leftover.
  const Problem p = wave("meshes/cgal/homer.off");
  Eigen::VectorXd other = p.weights;
  for (int i = 0; i < other.size(); ++i) other[i] = i % 3 == 1 ? 0.0 : 2.0;  // another free set
  const MatX3d moved = p.targets.array() * 1.01;
  for (const LaplacianSolver solver : {LaplacianSolver::Simplicial, LaplacianSolver::Supernodal}) {
    LaplacianOptions o;
    o.solver = solver;
    LaplacianDeformer deformer(p.mesh.V, p.mesh.F, o);
    LaplacianStats s;
    const MatX3d X1 = deformer.deform(p.targets, p.weights, &s);
    const MatX3d X2 = deformer.deform(moved, other);
    CHECK(X1 == laplacian_deform(p.mesh.V, p.mesh.F, p.targets, p.weights, o));
    CHECK(X2 == laplacian_deform(p.mesh.V, p.mesh.F, moved, other, o));
    CHECK((X1 - X2).norm() > 1e-6 * X1.norm());
    CHECK(s.prepare_seconds > 0.0);
    CHECK_THROWS_AS(deformer.deform(p.targets.topRows(10), p.weights), InvalidInput);
  }
}

TEST_CASE("the simplicial deformation gives the same bits on any number of threads",
          "[symmetrize][laplacian]") {
  // Its factorization splits the elimination tree between the threads (camel's splits).
  const Problem p = wave("meshes/cgal/camel.off");
  LaplacianOptions o;
  o.solver = LaplacianSolver::Simplicial;
  o.threads = 1;
  const MatX3d X1 = laplacian_deform(p.mesh.V, p.mesh.F, p.targets, p.weights, o);
  o.threads = 2;
  LaplacianStats s;
  const MatX3d X2 = laplacian_deform(p.mesh.V, p.mesh.F, p.targets, p.weights, o, &s);
  CHECK(std::string(s.solver) == "subtree-ldlt");
  CHECK(X1 == X2);
  CHECK((X1 - p.mesh.V).cwiseAbs().maxCoeff() > 0.0);
}

TEST_CASE("laplacian_deform refuses mismatched or negative input", "[symmetrize][laplacian]") {
  const Problem p = wave("meshes/cgal/homer.off");
  Eigen::VectorXd negative = p.weights;
  negative[3] = -1.0;
  CHECK_THROWS_AS(laplacian_deform(p.mesh.V, p.mesh.F, p.targets, negative), InvalidInput);
  CHECK_THROWS_AS(laplacian_deform(p.mesh.V, p.mesh.F, p.targets.topRows(10), p.weights), InvalidInput);
}
