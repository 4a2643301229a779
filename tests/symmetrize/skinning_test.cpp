// Bone weights on real meshes: what the skinning promises (rows that sum to 1, the heaviest
// bone and the rigidity read off the rows, no tiny weights), that the smoothing makes the
// weights vary smoothly over the surface, and that the thread count does not matter.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "skelsym/io/mesh_io.h"
#include "skelsym/skeleton/bones.h"
#include "skelsym/skeleton/extract_skeleton.h"
#include "skelsym/skeleton/key_graph.h"
#include "skelsym/symmetrize/skinning.h"
#include "support/data_paths.h"

using namespace skelsym;
using skelsym::test::shared_data;

namespace {

struct Rig {
  SurfaceMesh mesh;
  SkeletonGraph skeleton;
  BoneSet bones;
};

Rig rig(const std::string& file) {
  Rig r;
  r.mesh = read_mesh(shared_data(file));
  r.skeleton = extract_skeleton(r.mesh).skeleton;
  r.bones = skeleton_bones(r.skeleton, key_graph(r.skeleton),
                           r.skeleton.normalization.length_from_unit(0.02));
  return r;
}

// The q-quantile over the mesh's edges of the L1 difference between the two ends' weight rows.
double edge_jump(const BoneWeights& w, const MatX3i& F, double q) {
  std::vector<double> jumps;
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const Eigen::SparseVector<double> d = w.W.row(F(f, k)) - w.W.row(F(f, (k + 1) % 3));
      jumps.push_back(d.cwiseAbs().sum());
    }
  const auto at = jumps.begin() + static_cast<long>(q * static_cast<double>(jumps.size() - 1));
  std::nth_element(jumps.begin(), at, jumps.end());
  return *at;
}

}  // namespace

TEST_CASE("bone weights: unit rows, the heaviest bone, no tiny weights", "[symmetrize][skinning]") {
  for (const char* file : {"meshes/cgal/camel.off", "meshes/tosca_5k/david0.off"}) {
    INFO(file);
    const Rig r = rig(file);
    SkinningOptions o;
    const BoneWeights w = bone_weights(r.mesh.V, r.mesh.F, r.skeleton, r.bones, o);
    REQUIRE(w.W.rows() == r.mesh.num_vertices());
    REQUIRE(w.W.cols() == static_cast<long>(r.bones.bones.size()));
    int bad_sum = 0, tiny = 0, bad_heaviest = 0;
    for (int v = 0; v < r.mesh.num_vertices(); ++v) {
      double sum = 0, best = -1;
      int arg = -1;
      for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(w.W, v); it; ++it) {
        sum += it.value();
        tiny += it.value() < o.min_weight;
        if (it.value() > best) best = it.value(), arg = static_cast<int>(it.col());
      }
      bad_sum += std::abs(sum - 1.0) > 1e-12;
      bad_heaviest += arg != w.heaviest[static_cast<std::size_t>(v)] || best != w.rigidity[v];
    }
    CHECK(bad_sum == 0);
    CHECK(tiny == 0);
    CHECK(bad_heaviest == 0);
  }
}

TEST_CASE("bone weights: the smoothing makes them vary smoothly, on any thread count",
          "[symmetrize][skinning]") {
  // Without smoothing the weights jump where the skeleton's vertex-to-node assignment changes:
  // a vertex on one bone beside a vertex on another. Three rounds of neighbour averaging spread
  // those seams out (measured 2026-12-23 on camel, the L1 jump of the weight rows across an
  // edge: 99th percentile 1.05 -> 0.47, largest 2.0 -> 0.70; the median rises, 0.045 -> 0.059).
  const Rig r = rig("meshes/cgal/camel.off");
  SkinningOptions rough, one_thread, two_threads;
  rough.smoothing_rounds = 0;
  one_thread.threads = 1;
  two_threads.threads = 2;
  const BoneWeights w0 = bone_weights(r.mesh.V, r.mesh.F, r.skeleton, r.bones, rough);
  const BoneWeights w1 = bone_weights(r.mesh.V, r.mesh.F, r.skeleton, r.bones, one_thread);
  const BoneWeights w2 = bone_weights(r.mesh.V, r.mesh.F, r.skeleton, r.bones, two_threads);
  const double jump0 = edge_jump(w0, r.mesh.F, 0.99), jump1 = edge_jump(w1, r.mesh.F, 0.99);
  WARN("99th percentile of the weights' jump across an edge: " << jump0 << " without smoothing, "
                                                               << jump1 << " with");
  CHECK(jump1 < 0.6 * jump0);
  CHECK(edge_jump(w1, r.mesh.F, 1.0) < 1.0);  // no edge switches from one bone to another
  CHECK(w1.W.nonZeros() == w2.W.nonZeros());
  CHECK(std::equal(w1.W.innerIndexPtr(), w1.W.innerIndexPtr() + w1.W.nonZeros(),
                   w2.W.innerIndexPtr()));
  CHECK(Eigen::Map<const Eigen::VectorXd>(w1.W.valuePtr(), w1.W.nonZeros()) ==
        Eigen::Map<const Eigen::VectorXd>(w2.W.valuePtr(), w2.W.nonZeros()));
  CHECK(w1.heaviest == w2.heaviest);
}
