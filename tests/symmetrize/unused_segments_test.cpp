// Removal of unused segments before averaging (SIS §5.1 edit b; unused_segments.h): a lone
// lateral limb goes with its surface, the cut is capped into a valid closed surface, the
// vertex maps hold, central parts and real models are left alone, and it is deterministic.
#include <catch2/catch.hpp>

#include <cmath>

#include "skelsym/backbone/backbone.h"
#include "skelsym/core/exceptions.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/mesh/mesh_check.h"
#include "skelsym/mesh/self_intersection.h"
#include "skelsym/skeleton/extract_skeleton.h"
#include "skelsym/symmetrize/symmetrize.h"
#include "skelsym/symmetrize/unused_segments.h"
#include "support/data_paths.h"
#include "support/figure_generator.h"

using namespace skelsym;
using namespace skelsym::test;

namespace {

int nearest_vertex(const MatX3d& V, const Vec3& p, double* distance = nullptr) {
  int best = 0;
  double d = std::numeric_limits<double>::infinity();
  for (int v = 0; v < V.rows(); ++v) {
    const double e = (V.row(v).transpose() - p).squaredNorm();
    if (e < d) d = e, best = v;
  }
  if (distance) *distance = std::sqrt(d);
  return best;
}

// Kept vertices sit at their input positions and the two maps are inverse to each other.
void check_maps(const SurfaceMesh& in, const UnusedSegmentResult& u) {
  REQUIRE(static_cast<int>(u.vertex_map_old_to_new.size()) == in.num_vertices());
  REQUIRE(static_cast<int>(u.vertex_map_new_to_old.size()) == u.mesh.num_vertices());
  int bad = 0, kept = 0;
  for (int v = 0; v < in.num_vertices(); ++v) {
    const int w = u.vertex_map_old_to_new[v];
    if (w < 0) continue;
    ++kept;
    if (u.vertex_map_new_to_old[w] != v || u.mesh.V.row(w) != in.V.row(v)) ++bad;
  }
  CHECK(bad == 0);
  // Kept vertices come first, in input order.
  for (int w = 1; w < kept; ++w) CHECK(u.vertex_map_new_to_old[w - 1] < u.vertex_map_new_to_old[w]);
}

}  // namespace

TEST_CASE("average mode removes a lone arm with its surface", "[symmetrize][unused][generated][slow]") {
  // Humans with the left arm (limb 0) removed: the backbone search runs P from the lone right
  // arm's tip (an end of P matches itself with affinity 1), and that arm is lateral with
  // nothing at its mirror image. Measured on seeds 1-4: removed on all four.
  int removed = 0;
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    INFO("seed " << seed);
    FigureOptions fo = human_preset(seed);
    fo.remove_limbs = {0};
    const Figure f = make_figure(fo);
    const Limb* lone = f.limb(1);
    REQUIRE(lone != nullptr);
    const SkeletonExtractionResult sk = extract_skeleton(f.mesh);
    const BackboneResult b = detect_backbone(sk.skeleton, BackboneOptions::recommended());
    const SymmetrizeResult r = symmetrize(f.mesh, b.skeleton, b.path, b.pairs);
    for (const auto& w : r.warnings) WARN(w);
    const UnusedSegmentResult& u = r.unused;
    if (u.removed.size() != 1) continue;
    ++removed;
    // What went is the lone arm: its tip vertex is gone, and no surface is left near it.
    const int tip = nearest_vertex(f.mesh.V, lone->tip);
    CHECK(u.vertex_map_old_to_new[tip] < 0);
    double left = 0;
    nearest_vertex(r.mesh.V, lone->tip, &left);
    CHECK(left > 0.5 * lone->length);
    CHECK(u.removed[0].removed_vertices > 0);
    CHECK_FALSE(u.removed[0].on_limb);
    // Nothing else: the legs and the head are kept (their tips map to output vertices).
    for (const Limb& l : f.limbs)
      if (l.id != 1) CHECK(u.vertex_map_old_to_new[nearest_vertex(f.mesh.V, l.tip)] >= 0);
    check_maps(f.mesh, u);
    // The averaged output is the trimmed shape's vertices, closed and valid.
    CHECK(r.mesh.num_vertices() == u.mesh.num_vertices());
    CHECK(r.mesh.F == u.mesh.F);
    CHECK(r.mesh.num_vertices() < f.mesh.num_vertices());
    const MeshCheck mc = check_mesh(r.mesh);
    INFO(mc.summary());
    CHECK(mc.closed);
    CHECK(mc.manifold);
    CHECK(mc.components == 1);
    CHECK(mc.signed_volume > 0);
    CHECK(count_self_intersections(u.mesh, 10) == 0);
    CHECK(static_cast<int>(r.symmetric_map.size()) == r.mesh.num_vertices());
    CHECK(r.pairs.size() == 1);  // the legs, still averaged
  }
  CHECK(removed >= 3);
}

TEST_CASE("average mode removes a claw on one arm or leg only", "[symmetrize][unused][generated][slow]") {
  // Humans with a claw on the left arm (limb 0) or the left leg (limb 2): an unpaired branch
  // inside a paired limb whose partner has none. Measured on seeds 1-4: removed on 7 of 8
  // (arm seed 2: the skeleton has no end node there).
  int removed = 0, tried = 0;
  for (const int limb : {0, 2})
    for (std::uint32_t seed = 1; seed <= 4; ++seed) {
      INFO("limb " << limb << ", seed " << seed);
      FigureOptions fo = human_preset(seed);
      fo.claw_limbs = {limb};
      const Figure f = make_figure(fo);
      REQUIRE(f.claw_tips.size() == 1);
      const SkeletonExtractionResult sk = extract_skeleton(f.mesh);
      const BackboneResult b = detect_backbone(sk.skeleton, BackboneOptions::recommended());
      const SymmetrizeResult r = symmetrize(f.mesh, b.skeleton, b.path, b.pairs);
      ++tried;
      const UnusedSegmentResult& u = r.unused;
      if (u.removed.size() != 1) continue;
      ++removed;
      CHECK(u.removed[0].on_limb);
      CHECK((b.skeleton.positions.row(u.removed[0].end_node).transpose() - f.claw_tips[0]).norm() < 0.05);
      CHECK(u.vertex_map_old_to_new[nearest_vertex(f.mesh.V, f.claw_tips[0])] < 0);
      for (const Limb& l : f.limbs) CHECK(u.vertex_map_old_to_new[nearest_vertex(f.mesh.V, l.tip)] >= 0);
      // A claw, not the limb: a small part of the surface went.
      CHECK(u.removed[0].removed_vertices > 0);
      CHECK(u.removed[0].removed_vertices < f.mesh.num_vertices() / 20);
      check_maps(f.mesh, u);
      const MeshCheck mc = check_mesh(r.mesh);
      INFO(mc.summary());
      CHECK(mc.closed);
      CHECK(mc.manifold);
      CHECK(mc.components == 1);
      CHECK(count_self_intersections(u.mesh, 10) == 0);
      CHECK(r.pairs.size() == 2);  // arms and legs still averaged
    }
  CHECK(removed >= tried - 2);
}

TEST_CASE("unused-segment removal is optional and deterministic", "[symmetrize][unused][generated]") {
  FigureOptions fo = human_preset(2);
  fo.remove_limbs = {0};
  fo.voxel = 0.02;  // coarser: this test is about bookkeeping, not accuracy
  const Figure f = make_figure(fo);
  const SkeletonExtractionResult sk = extract_skeleton(f.mesh);
  const BackboneResult b = detect_backbone(sk.skeleton, BackboneOptions::recommended());
  const UnusedSegmentResult u1 = remove_unused_segments(f.mesh, b.skeleton, b.path, b.pairs);
  const UnusedSegmentResult u2 = remove_unused_segments(f.mesh, b.skeleton, b.path, b.pairs);
  CHECK(u1.mesh.V == u2.mesh.V);
  CHECK(u1.mesh.F == u2.mesh.F);
  CHECK(u1.vertex_map_old_to_new == u2.vertex_map_old_to_new);
  CHECK(u1.node_old_to_new == u2.node_old_to_new);
  // The trimmed skeleton is this mesh's: every output vertex belongs to exactly one node.
  std::vector<int> owner(static_cast<std::size_t>(u1.mesh.num_vertices()), 0);
  for (const auto& s : u1.skeleton.samples)
    for (const int v : s) ++owner[static_cast<std::size_t>(v)];
  CHECK(std::all_of(owner.begin(), owner.end(), [](int c) { return c == 1; }));
  for (const int n : u1.backbone) CHECK((n >= 0 && n < u1.skeleton.num_nodes()));

  SymmetrizeOptions keep;
  keep.remove_unused = false;
  const SymmetrizeResult r = symmetrize(f.mesh, b.skeleton, b.path, b.pairs, keep);
  CHECK(r.mesh.num_vertices() == f.mesh.num_vertices());
  CHECK(r.mesh.F == f.mesh.F);
  CHECK(r.unused.removed.empty());

  UnusedSegmentOptions bad;
  bad.body_radius_factor = 0.5;
  CHECK_THROWS_AS(remove_unused_segments(f.mesh, b.skeleton, b.path, b.pairs, bad), InvalidInput);
  CHECK_THROWS_AS(remove_unused_segments(SurfaceMesh{}, b.skeleton, b.path, b.pairs), InvalidInput);
}

TEST_CASE("unused-segment removal leaves complete figures and real models alone", "[symmetrize][unused][real]") {
  // A figure with all its limbs: nothing is unused.
  {
    FigureOptions fo = human_preset(3);
    fo.voxel = 0.02;
    const Figure f = make_figure(fo);
    const SkeletonExtractionResult sk = extract_skeleton(f.mesh);
    const BackboneResult b = detect_backbone(sk.skeleton, BackboneOptions::recommended());
    const UnusedSegmentResult u = remove_unused_segments(f.mesh, b.skeleton, b.path, b.pairs);
    CHECK(u.removed.empty());
    CHECK(u.mesh.num_vertices() == f.mesh.num_vertices());
  }
  // Real models whose unpaired parts are central (heads, tails) or have a partner on the
  // surface the matching missed (docs/symmetrize.md lists the survey of all 38).
  // cow.off: one ear was found beside a horn and the other not; the found ear's image on the
  // partner limb is on that ear's surface.
  for (const char* file : {"meshes/cgal/homer.off", "meshes/tosca_5k/horse0.off", "meshes/tosca_5k/wolf1.off",
                           "meshes/cgal/elk.off", "meshes/cgal/cow.off"}) {
    INFO(file);
    const SurfaceMesh m = read_mesh(shared_data(file));
    const SkeletonExtractionResult sk = extract_skeleton(m);
    const BackboneResult b = detect_backbone(sk.skeleton, BackboneOptions::recommended());
    const UnusedSegmentResult u = remove_unused_segments(m, b.skeleton, b.path, b.pairs);
    for (const auto& w : u.warnings) WARN(w);
    CHECK(u.removed.empty());
    CHECK(u.mesh.num_vertices() == m.num_vertices());
  }
}
