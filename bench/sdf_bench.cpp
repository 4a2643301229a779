// skelsym-bench-sdf: the shape diameter on sampled faces with the library's ray caster and with
// CGAL's, side by side in one run (the same faces, one thread each), and how many faces agree.
//
//   skelsym-bench-sdf [--runs N] [--faces K] [mesh ...]   (default: camel, man, armadillo,
//   armadillo x4)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench_common.h"
#include "skelsym/core/stopwatch.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/mesh/shape_diameter.h"

using namespace skelsym;
using bench::median;

int main(int argc, char** argv) {
  int runs = 5, sample = 3000;
  std::vector<std::string> paths;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (bench::count_option("--runs", argc, argv, i, runs) ||
        bench::count_option("--faces", argc, argv, i, sample))
      continue;
    if (a == "--help" || a == "-h") {
      std::puts(
          "usage: skelsym-bench-sdf [--runs N] [--faces K] [mesh ...]  (\"x4:\" before a path: "
          "subdivided)");
      return 0;
    }
    paths.push_back(a);
  }
  paths = bench::meshes_or(paths, SKELSYM_SHARED_DATA_DIR,
                           {"camel.off", "man.off", "armadillo.off", "x4:armadillo.off"});
  std::printf(
      "one thread each; %d sampled faces (evenly spaced), 25 rays per face; median of %d runs\n\n",
      sample, runs);
  std::puts(
      "| mesh | V | F | faces | own caster (s) | CGAL's (s) | speed-up | µs per ray, own / CGAL | "
      "faces agreeing within 1e-9 |");
  std::puts("|---|---|---|---|---|---|---|---|---|");
  for (const std::string& path : paths) {
    SurfaceMesh mesh;
    if (!bench::load_case(path, path, mesh)) continue;
    std::vector<int> faces;
    const int step = std::max(1, mesh.num_faces() / sample);
    for (int f = 0; f < mesh.num_faces(); f += step) faces.push_back(f);
    SdfOptions own, cgal;
    own.threads = cgal.threads = 1;
    cgal.ray_caster = SdfRayCaster::CgalAabb;
    std::vector<double> t_own, t_cgal;
    Eigen::VectorXd a, b;
    for (int r = 0; r < runs; ++r) {  // interleaved, so that drift of the machine hits both
      Stopwatch c1;
      a = shape_diameter(mesh, faces, own);
      t_own.push_back(c1.seconds());
      Stopwatch c2;
      b = shape_diameter(mesh, faces, cgal);
      t_cgal.push_back(c2.seconds());
    }
    int agree = 0;
    for (Eigen::Index k = 0; k < a.size(); ++k)
      agree +=
          (std::isnan(a(k)) && std::isnan(b(k))) || std::abs(a(k) - b(k)) <= 1e-9 * std::abs(b(k));
    const double rays = 25.0 * static_cast<double>(faces.size());
    std::printf("| %s | %d | %d | %zu | %.3f | %.3f | %.1f× | %.2f / %.2f | %d of %zu |\n",
                path.c_str(), mesh.num_vertices(), mesh.num_faces(), faces.size(), median(t_own),
                median(t_cgal), median(t_cgal) / median(t_own), 1e6 * median(t_own) / rays,
                1e6 * median(t_cgal) / rays, agree, faces.size());
  }
  return 0;
}
