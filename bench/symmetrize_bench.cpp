// skelsym-bench-symmetrize: symmetrization (skeleton and backbone given) against one sparse
// Cholesky factor-and-solve of the same mesh's cotangent Laplacian, side by side in one run.
//
//   skelsym-bench-symmetrize [--runs N] [mesh ...]   (default: a ~10k and a ~100k mesh)
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/SparseCholesky>

#include "bench_common.h"
#include "skelsym/backbone/backbone.h"
#include "skelsym/core/stopwatch.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/skeleton/extract_skeleton.h"
#include "skelsym/symmetrize/laplacian.h"
#include "skelsym/symmetrize/symmetrize.h"

using namespace skelsym;
using bench::median;

namespace {

// The reference: factor −Δ + εI (SPD) once and solve for x, y, z.
double cholesky_seconds(const SurfaceMesh& m) {
  Stopwatch clock;
  Eigen::SparseMatrix<double> A = -cotangent_laplacian(m.V, m.F);
  for (int i = 0; i < A.rows(); ++i) A.coeffRef(i, i) += 1e-8;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(A);
  const Eigen::MatrixXd X = ldlt.solve(Eigen::MatrixXd(m.V));
  if (!X.allFinite()) std::fprintf(stderr, "warning: reference solve not finite\n");
  return clock.seconds();
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 3;
  bool refine_map = false;
  std::vector<std::pair<std::string, std::string>> cases;  // name, path ("x4:" prefix = subdivided)
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
    else if (a == "--refine-map")
      refine_map = true;
    else if (a == "--help" || a == "-h") {
      std::puts(
          "usage: skelsym-bench-symmetrize [--runs N] [--refine-map] [mesh ...]\n"
          "  --refine-map: instead of the stage table, symmetrize with and without the geodesic "
          "map\n"
          "                refinement (SymmetrizeOptions::refine_map), side by side");
      return 0;
    } else cases.emplace_back(a, a);
  }
  const std::string shared = SKELSYM_SHARED_DATA_DIR;
  if (cases.empty()) {
    cases = {{"camel.off", shared + "/meshes/cgal/camel.off"},
             {"man.off", shared + "/meshes/cgal/man.off"},
             {"man.off x4 (subdivided)", "x4:" + shared + "/meshes/cgal/man.off"},
             {"armadillo.off x4 (subdivided)", "x4:" + shared + "/meshes/cgal/armadillo.off"}};
  }
  if (refine_map) {
    std::printf(
        "symmetrize on %u threads, without and with the geodesic map refinement (medians)\n\n",
        std::max(1u, std::thread::hardware_concurrency()));
    std::puts(
        "| mesh | V | symmetrize | symmetrize, refine_map | of which the refinement | refined map "
        "reported | "
        "involution violation without / with |");
    std::puts("|---|---|---|---|---|---|---|");
    for (const auto& [name, path] : cases) {
      SurfaceMesh mesh;
      if (!bench::load_case(name, path, mesh)) continue;
      const BackboneResult b =
          detect_backbone(extract_skeleton(mesh).skeleton, BackboneOptions::recommended());
      SymmetrizeOptions refined;
      refined.refine_map = true;
      std::vector<double> plain_s, refined_s, refine_s;
      double v0 = 0, v1 = 0;
      bool used = false;
      for (int r = 0; r < runs; ++r) {
        const SymmetrizeResult p = symmetrize(mesh, b.skeleton, b.path, b.pairs);
        const SymmetrizeResult q = symmetrize(mesh, b.skeleton, b.path, b.pairs, refined);
        plain_s.push_back(p.seconds.total), refined_s.push_back(q.seconds.total);
        refine_s.push_back(q.seconds.map_refinement);
        v0 = p.involution_violation, v1 = q.involution_violation, used = q.map_refined_vertices > 0;
      }
      std::printf("| %s | %d | %.2f | %.2f | %.2f | %s | %.1f%% / %.1f%% |\n", name.c_str(),
                  mesh.num_vertices(), median(plain_s), median(refined_s), median(refine_s),
                  used ? "yes" : "no (over 5% left unpaired)", 100 * v0, 100 * v1);
      std::fflush(stdout);
    }
    return 0;
  }
  std::printf("symmetrize on %u threads (the default: all hardware threads); the reference Cholesky (Eigen's SimplicialLDLT) and the "
              "\"1 thread\" columns on one\n\n",
              std::max(1u, std::thread::hardware_concurrency()));
  std::puts("| mesh | V | F | symmetrize (median) | of which: unused segments | correspondence | skinning | reflection "
            "| deformation | measures | Cholesky factor+solve of Δ | ratio | pairs | deformation solver | "
            "symmetrize, simplicial LDLᵀ forced | symmetrize, 1 thread | ratio, 1 thread |");
  std::puts("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
  for (const auto& [name, path] : cases) {
    SurfaceMesh mesh;
    if (!bench::load_case(name, path, mesh)) continue;
    const SkeletonExtractionResult sk = extract_skeleton(mesh);
    const BackboneResult b = detect_backbone(sk.skeleton, BackboneOptions::recommended());
    std::vector<double> total, unused, corr, skin, refl, deform, meas, chol, simplicial, single;
    std::size_t pairs = 0;
    std::string solver;
    SymmetrizeOptions with_simplicial;
    with_simplicial.laplacian.solver = LaplacianSolver::Simplicial;
    SymmetrizeOptions one_thread;  // the reference Cholesky runs on one thread
    one_thread.threads = 1;
    for (int r = 0; r < runs; ++r) {
      const SymmetrizeResult s = symmetrize(mesh, b.skeleton, b.path, b.pairs);
      total.push_back(s.seconds.total), unused.push_back(s.seconds.unused);
      corr.push_back(s.seconds.correspondence);
      skin.push_back(s.seconds.skinning), refl.push_back(s.seconds.reflection);
      deform.push_back(s.seconds.deformation), meas.push_back(s.seconds.measures);
      pairs = s.pairs.size();
      solver = s.laplacian.solver;
      chol.push_back(cholesky_seconds(mesh));
      simplicial.push_back(symmetrize(mesh, b.skeleton, b.path, b.pairs, with_simplicial).seconds.total);
      single.push_back(symmetrize(mesh, b.skeleton, b.path, b.pairs, one_thread).seconds.total);
    }
    std::printf(
        "| %s | %d | %d | **%.3f** | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.4f | %.1f× | %zu "
        "| %s | %.2f | %.2f | %.1f× |\n",
        name.c_str(), mesh.num_vertices(), mesh.num_faces(), median(total), median(unused),
        median(corr), median(skin), median(refl), median(deform), median(meas), median(chol),
        median(total) / median(chol), pairs, solver.c_str(), median(simplicial), median(single),
        median(single) / median(chol));
    std::fflush(stdout);
  }
  return 0;
}
