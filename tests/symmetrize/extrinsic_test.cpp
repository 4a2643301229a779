// Extrinsic symmetrization (SIS Figs. 1 and 9): after averaging, the pose is straightened so
// that the reflection becomes a mirror plane. Checked on generated figures posed
// independently and on articulated TOSCA shapes against their ground-truth mirror pairs.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>

#include "skelsym/backbone/backbone.h"
#include "skelsym/core/exceptions.h"
#include "skelsym/core/normalization.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/skeleton/extract_skeleton.h"
#include "skelsym/symmetrize/extrinsic.h"
#include "skelsym/symmetrize/symmetrize.h"
#include "support/data_paths.h"
#include "support/figure_generator.h"
#include "support/symmetry_eval.h"

using namespace skelsym;
using namespace skelsym::test;

namespace {

struct Straightened {
  SymmetrizeResult intrinsic;
  ExtrinsicResult extrinsic;
};

Straightened run(const SurfaceMesh& mesh) {
  Straightened s;
  const SkeletonExtractionResult sk = extract_skeleton(mesh);
  const BackboneResult b = detect_backbone(sk.skeleton, BackboneOptions::recommended());
  s.intrinsic = symmetrize(mesh, b.skeleton, b.path, b.pairs);
  s.extrinsic = extrinsic_symmetrize(s.intrinsic.mesh, s.intrinsic.symmetric_map, s.intrinsic.skeleton.skeleton,
                                     s.intrinsic.bones);
  return s;
}

// Mean distance from a vertex sample's mirror image to the nearest vertex, / diagonal: small
// only if the surface itself is symmetric about the plane (independent of any vertex map).
double surface_mirror_error(const MatX3d& V, const MirrorPlane& plane) {
  const int step = std::max<int>(1, static_cast<int>(V.rows()) / 800);
  double sum = 0.0;
  int count = 0;
  for (Eigen::Index i = 0; i < V.rows(); i += step) {
    const Vec3 q = plane.reflect(V.row(i).transpose());
    double nearest = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < V.rows(); ++j) nearest = std::min(nearest, (V.row(j).transpose() - q).squaredNorm());
    sum += std::sqrt(nearest);
    ++count;
  }
  return sum / count / bounding_box_diagonal(V);
}

// The mirror error of ground-truth pairs (i, j) about the plane fitted to them.
double ground_truth_mirror_error(const MatX3d& V, const std::vector<std::array<int, 2>>& pairs) {
  std::vector<int> map(static_cast<std::size_t>(V.rows()));
  for (int i = 0; i < static_cast<int>(map.size()); ++i) map[i] = i;
  for (const auto& p : pairs) map[p[0]] = p[1], map[p[1]] = p[0];
  return mirror_error(V, map, fit_mirror_plane(V, map));
}

}  // namespace

TEST_CASE("extrinsic: independently posed generated figures become mirror-symmetric", "[symmetrize][extrinsic][slow]") {
  for (std::uint32_t seed = 1; seed <= 2; ++seed)
    for (const bool quadruped : {false, true}) {
      INFO((quadruped ? "quadruped " : "human ") << seed);
      const Figure f = make_figure(quadruped ? quadruped_preset(seed) : human_preset(seed));
      const Straightened s = run(f.mesh);
      const SurfaceMesh& out = s.extrinsic.mesh;
      REQUIRE(out.num_vertices() == f.mesh.num_vertices());
      CHECK(out.F == f.mesh.F);
      const double before = surface_mirror_error(s.intrinsic.mesh.V, fit_mirror_plane(s.intrinsic.mesh.V, s.intrinsic.symmetric_map));
      const double after = surface_mirror_error(out.V, s.extrinsic.plane);
      WARN("surface mirror error " << 100 * before << "% -> " << 100 * after << "% of the diagonal");
      // Measured: 1.3–2.5% -> 0.30–0.36%.
      CHECK(after < 0.006);
      CHECK(after < before / 3);
      CHECK(s.extrinsic.mirror_error_after < s.extrinsic.mirror_error_before / 3);
      const DeformationCheck dc = compare_faces(f.mesh, out);
      CHECK(dc.closed_manifold);
      // Size of the limbs kept: the straightened shape's bounding-box diagonal within 10%.
      CHECK(std::abs(bounding_box_diagonal(out.V) / bounding_box_diagonal(f.mesh.V) - 1.0) < 0.1);
    }
}

// The straightening follows *our* intrinsic map, so this also checks that map where it counts.
// Measured (ground-truth pairs' mirror error, % of the diagonal): david1 14.4 -> 4.0,
// cat1 3.8 -> 2.5, victoria1 5.5 -> 3.6 (before the torso-plane refinement and the limb-length
// guards it went the wrong way on cat1 and victoria1).
TEST_CASE("extrinsic: articulated TOSCA shapes are straightened (ground-truth mirror pairs)", "[symmetrize][extrinsic][real][slow]") {
  for (const char* name : {"david1", "cat1", "victoria1"}) {
    INFO(name);
    const std::string base = shared_data(std::string("meshes/tosca_5k/") + name);
    const SurfaceMesh mesh = read_mesh(base + ".off");
    const auto gt = read_tosca_5k_pairs(base, mesh.num_vertices());
    const Straightened s = run(mesh);
    const double before = ground_truth_mirror_error(mesh.V, gt);
    const double after = ground_truth_mirror_error(s.extrinsic.mesh.V, gt);
    WARN(name << ": ground-truth pairs' mirror error " << 100 * before << "% -> " << 100 * after << "%");
    CHECK(after < before);
    CHECK(after < 0.05);  // the true mirror pairs lie within 5% of the diagonal of each other's image
    CHECK(compare_faces(mesh, s.extrinsic.mesh).closed_manifold);
  }
}

TEST_CASE("extrinsic: the same input gives the same output", "[symmetrize][extrinsic]") {
  const SurfaceMesh mesh = read_mesh(shared_data("meshes/tosca_5k/cat1.off"));
  const Straightened a = run(mesh), b = run(mesh);
  CHECK(a.extrinsic.mesh.V == b.extrinsic.mesh.V);
}

TEST_CASE("extrinsic: bad input gets InvalidInput", "[symmetrize][extrinsic]") {
  const SurfaceMesh mesh = read_mesh(shared_data("meshes/tosca_5k/cat1.off"));
  const Straightened s = run(mesh);
  const SymmetrizeResult& r = s.intrinsic;
  std::vector<int> short_map(r.symmetric_map.begin(), r.symmetric_map.end() - 1);
  CHECK_THROWS_AS(extrinsic_symmetrize(r.mesh, short_map, r.skeleton.skeleton, r.bones), InvalidInput);
  std::vector<int> bad = r.symmetric_map;
  bad[3] = r.mesh.num_vertices();
  CHECK_THROWS_AS(extrinsic_symmetrize(r.mesh, bad, r.skeleton.skeleton, r.bones), InvalidInput);
  std::vector<int> identity(r.symmetric_map.size());
  for (std::size_t i = 0; i < identity.size(); ++i) identity[i] = static_cast<int>(i);
  CHECK_THROWS_AS(fit_mirror_plane(r.mesh.V, identity), InvalidInput);  // no pair to fit to
  ExtrinsicOptions o;
  o.rounds = 0;
  CHECK_THROWS_AS(extrinsic_symmetrize(r.mesh, r.symmetric_map, r.skeleton.skeleton, r.bones, o), InvalidInput);
  CHECK_THROWS_AS(extrinsic_symmetrize(r.mesh, r.symmetric_map, r.skeleton.skeleton, BoneSet{}), InvalidInput);
}
