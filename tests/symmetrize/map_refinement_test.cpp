// The symmetric map's refinement by geodesic consistency (map_refinement.h), against TOSCA's
// ground-truth mirror pairs (error = geodesic distance / √area, counted within 0.05).
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include "skelsym/backbone/backbone.h"
#include "skelsym/core/exceptions.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/skeleton/extract_skeleton.h"
#include "skelsym/symmetrize/map_refinement.h"
#include "skelsym/symmetrize/symmetrize.h"
#include "support/data_paths.h"
#include "support/symmetry_eval.h"

using namespace skelsym;
using namespace skelsym::test;

TEST_CASE("refine_symmetric_map rejects maps that do not fit the mesh", "[symmetrize][map-refinement]") {
  const SurfaceMesh mesh = read_mesh(shared_data("meshes/tosca_5k/cat0.off"));
  std::vector<int> map(static_cast<std::size_t>(mesh.num_vertices()));
  for (int v = 0; v < mesh.num_vertices(); ++v) map[v] = v;
  std::vector<int> short_map(map.begin(), map.end() - 1);
  CHECK_THROWS_AS(refine_symmetric_map(mesh, short_map), InvalidInput);
  std::vector<int> bad = map;
  bad[3] = mesh.num_vertices();
  CHECK_THROWS_AS(refine_symmetric_map(mesh, bad), InvalidInput);
  bad[3] = -1;
  CHECK_THROWS_AS(refine_symmetric_map(mesh, bad), InvalidInput);
  // No mutual pair to take landmarks from.
  std::vector<int> shifted = map;
  for (int v = 0; v < mesh.num_vertices(); ++v) shifted[v] = (v + 1) % mesh.num_vertices();
  CHECK_THROWS_AS(refine_symmetric_map(mesh, shifted), InvalidInput);
  SurfaceMesh broken = mesh;
  broken.F(0, 1) = mesh.num_vertices();
  CHECK_THROWS_AS(refine_symmetric_map(broken, map), InvalidInput);
  SurfaceMesh not_finite = mesh;
  not_finite.V(5, 2) = std::nan("");
  CHECK_THROWS_AS(refine_symmetric_map(not_finite, map), InvalidInput);
  MapRefinementOptions none;
  none.landmarks = 0;
  CHECK_THROWS_AS(refine_symmetric_map(mesh, map, none), InvalidInput);
}

TEST_CASE("TOSCA: the geodesic refinement brings the symmetric map closer to the ground truth",
          "[symmetrize][map-refinement][tosca]") {
  // Measured 2026-12-24 with 96 landmark pairs and the torso planes' turned starts
  // (docs/symmetrize.md): david1 86.1 → 90.7%, victoria1 88.7 → 90.7%, cat1 94.3 → 95.7%
  // within 0.05. Since the pair swaps and the far pairs' release of the map it starts from
  // (session 23), that map is better, and the refinement's own greedy matching gave some of it
  // back (david1 91.2 → 90.4%, victoria1 92.2 → 90.8%) until it got pair swaps of its own:
  // david1 91.2 → 94.9%, victoria1 92.2 → 92.2%, horse5 95.1 → 98.4%, wolf0 97.8 → 99.6%; the
  // 13 shapes' mean 96.9 → 98.1%. Since the ends' ICP starts shifted too (session 24), horse5's
  // default is 97.3% and the refinement gains less there (98.5%). The output shape does not
  // depend on the map's refinement.
  int pruned = 0;
  for (const auto& [shape, gain, least] :
       std::vector<std::tuple<std::string, double, double>>{{"horse5", 0.01, 0.90},
                                                            {"wolf0", 0.01, 0.90},
                                                            {"david1", 0.03, 0.90},
                                                            {"victoria1", -0.01, 0.90}}) {
    INFO(shape);
    const std::string base = shared_data("meshes/tosca_5k/" + shape);
    const SurfaceMesh mesh = read_mesh(base + ".off");
    const auto truth = read_tosca_5k_pairs(base, mesh.num_vertices());
    const BackboneResult b = detect_backbone(extract_skeleton(mesh).skeleton, BackboneOptions::recommended());
    SymmetrizeOptions refined;
    refined.refine_map = true;
    const SymmetrizeResult plain = symmetrize(mesh, b.skeleton, b.path, b.pairs);
    const SymmetrizeResult r = symmetrize(mesh, b.skeleton, b.path, b.pairs, refined);
    CHECK(r.mesh.V == plain.mesh.V);
    const double before = score_symmetric_map(plain.mesh, plain.symmetric_map, truth).fraction_within;
    const double after = score_symmetric_map(r.mesh, r.symmetric_map, truth).fraction_within;
    WARN(shape << ": " << 100 * before << "% -> " << 100 * after << "% within 0.05, violation "
               << 100 * r.involution_violation << "%, " << r.map_landmarks_kept << " of " << r.map_landmarks_sampled
               << " landmark pairs kept, " << r.map_refined_vertices << " images changed");
    CHECK(after >= before + gain);
    CHECK(after >= least);
    CHECK(r.involution_violation <= 0.05);
    CHECK(r.map_landmarks_kept >= r.map_landmarks_sampled / 3);
    // Without its pair swaps the refinement loses (david1 94.9 → 90.4%, victoria1 92.2 → 90.8%).
    SymmetrizeOptions unswapped = refined;
    unswapped.map_refinement.swap_rounds = 0;
    const SymmetrizeResult u = symmetrize(mesh, b.skeleton, b.path, b.pairs, unswapped);
    CHECK(u.involution_violation == r.involution_violation);  // a swap keeps every pair a pair
    CHECK(after >= score_symmetric_map(u.mesh, u.symmetric_map, truth).fraction_within);
    pruned += r.map_landmarks_kept < r.map_landmarks_sampled;
  }
  CHECK(pruned >= 3);  // some landmark pairs disagree: the pruning acts (on all but wolf0)
}

TEST_CASE("the geodesic refinement does not depend on the number of threads", "[symmetrize][map-refinement]") {
  const std::string base = shared_data("meshes/tosca_5k/david1");
  const SurfaceMesh mesh = read_mesh(base + ".off");
  const BackboneResult b = detect_backbone(extract_skeleton(mesh).skeleton, BackboneOptions::recommended());
  const SymmetrizeResult r = symmetrize(mesh, b.skeleton, b.path, b.pairs);
  MapRefinementOptions one;
  one.threads = 1;
  const MapRefinementResult r1 = refine_symmetric_map(mesh, r.symmetric_map, one);
  MapRefinementOptions three;
  three.threads = 3;
  const MapRefinementResult r3 = refine_symmetric_map(mesh, r.symmetric_map, three);
  CHECK(r1.map == r3.map);
  CHECK(r1.landmarks_kept == r3.landmarks_kept);
  CHECK(r1.changed > 0);
}

TEST_CASE("the map refinement is skipped, with a warning, above its vertex limit",
          "[symmetrize][map-refinement]") {
  const SurfaceMesh mesh = read_mesh(shared_data("meshes/tosca_5k/cat1.off"));
  const BackboneResult b =
      detect_backbone(extract_skeleton(mesh).skeleton, BackboneOptions::recommended());
  SymmetrizeOptions limited;
  limited.refine_map = true;
  limited.refine_map_max_vertices = mesh.num_vertices() - 1;
  const SymmetrizeResult plain = symmetrize(mesh, b.skeleton, b.path, b.pairs);
  const SymmetrizeResult r = symmetrize(mesh, b.skeleton, b.path, b.pairs, limited);
  CHECK(r.symmetric_map == plain.symmetric_map);
  CHECK(r.map_refined_vertices == 0);
  bool warned = false;
  for (const std::string& w : r.warnings)
    warned = warned || w.find("more than the map refinement's") != std::string::npos;
  CHECK(warned);
}
