// skelsym-bench-point-tree: the reflection stage's nearest-point search (skelsym's own k-d tree,
// PointTree::nearest) against nanoflann's as PointTree used it before (points copied side by
// side, leaves of 10, a one-entry result set), on the same queries: each vertex moved 20 times
// by Gaussian noise of 0.2% of the bounding box's diagonal (about where mirror images land),
// in vertex order, one thread.
//
//   skelsym-bench-point-tree [--runs N] [mesh ...]   (default: camel, man, armadillo x4)
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "../src/detail/point_tree.h"
#include "bench_common.h"
#include "skelsym/core/stopwatch.h"
#include "skelsym/io/mesh_io.h"

using namespace skelsym;
using bench::median;

namespace {

struct Cloud {
  std::vector<double> xyz;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return xyz.size() / 3; }
  [[nodiscard]] double kdtree_get_pt(std::size_t i, std::size_t d) const { return xyz[3 * i + d]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using Flann = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>,
                                                  Cloud, 3, std::size_t>;

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  std::vector<std::string> paths;
  for (int i = 1; i < argc; ++i) {
    if (bench::count_option("--runs", argc, argv, i, runs)) continue;
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
      std::printf(
          "usage: skelsym-bench-point-tree [--runs N] [mesh ...]  (\"x4:\" before a path: "
          "subdivided)\n");
      return 0;
    }
    paths.emplace_back(argv[i]);
  }
  paths = bench::meshes_or(paths, SKELSYM_SHARED_DATA_DIR,
                           {"camel.off", "man.off", "x4:armadillo.off"});
  std::printf(
      "| mesh | points | queries | own tree: build, ms | own tree: query, us | nanoflann: build, "
      "ms | nanoflann: query, us | same distance |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const std::string& path : paths) {
    SurfaceMesh mesh;
    if (!bench::load_case(path, path, mesh)) continue;
    const MatX3d& V = mesh.V;
    const double diagonal = (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
    std::mt19937 rng(1);
    std::normal_distribution<double> noise(0.0, 0.002 * diagonal);
    std::vector<Vec3> queries;
    for (int v = 0; v < V.rows(); ++v)
      for (int r = 0; r < 20; ++r)
        queries.push_back(V.row(v).transpose() + Vec3(noise(rng), noise(rng), noise(rng)));
    std::vector<double> own_build, own_query, flann_build, flann_query;
    long differ = 0;
    for (int run = 0; run < runs; ++run) {
      Stopwatch clock;
      const detail::PointTree tree(V);
      own_build.push_back(clock.seconds());
      clock.restart();
      std::vector<int> own(queries.size());
      for (std::size_t q = 0; q < queries.size(); ++q) own[q] = tree.nearest(queries[q]);
      own_query.push_back(clock.seconds());
      clock.restart();
      Cloud cloud{std::vector<double>(static_cast<std::size_t>(V.size()))};
      for (int v = 0; v < V.rows(); ++v)
        for (int d = 0; d < 3; ++d)
          cloud.xyz[3 * static_cast<std::size_t>(v) + static_cast<std::size_t>(d)] = V(v, d);
      Flann flann(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
      flann.buildIndex();
      flann_build.push_back(clock.seconds());
      clock.restart();
      std::vector<int> theirs(queries.size());
      for (std::size_t q = 0; q < queries.size(); ++q) {
        std::size_t idx = 0;
        double sq = 0;
        nanoflann::KNNResultSet<double, std::size_t> result(1);
        result.init(&idx, &sq);
        const double p[3] = {queries[q].x(), queries[q].y(), queries[q].z()};
        flann.findNeighbors(result, p, nanoflann::SearchParams());
        theirs[q] = static_cast<int>(idx);
      }
      flann_query.push_back(clock.seconds());
      if (run == 0)
        for (std::size_t q = 0; q < queries.size(); ++q)
          differ += (V.row(own[q]).transpose() - queries[q]).squaredNorm() !=
                    (V.row(theirs[q]).transpose() - queries[q]).squaredNorm();
    }
    const double n = static_cast<double>(queries.size());
    std::printf("| %s | %ld | %zu | %.2f | %.3f | %.2f | %.3f | %s |\n", path.c_str(),
                static_cast<long>(V.rows()), queries.size(), 1e3 * median(own_build),
                1e6 * median(own_query) / n, 1e3 * median(flann_build),
                1e6 * median(flann_query) / n,
                differ == 0 ? "all" : (std::to_string(differ) + " differ").c_str());
    std::fflush(stdout);
  }
  return 0;
}
