// The symmetric map against TOSCA's ground-truth mirror pairs (Kim et al. protocol: error =
// geodesic distance / √area; a pair counts when within 0.05). Per-shape figures go to
// docs/benchmarks.md.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "skelsym/backbone/backbone.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/skeleton/extract_skeleton.h"
#include "skelsym/symmetrize/symmetrize.h"

#include <Eigen/Geometry>
#include "support/data_paths.h"
#include "support/symmetry_eval.h"

using namespace skelsym;
using namespace skelsym::test;

namespace {

// One TOSCA shape with its skeleton and backbone, computed once; symmetrized per call.
struct ToscaChain {
  SurfaceMesh mesh;
  std::vector<std::array<int, 2>> ground_truth;
  BackboneResult backbone;

  explicit ToscaChain(const std::string& shape) {
    const std::string base = shared_data("meshes/tosca_5k/" + shape);
    mesh = read_mesh(base + ".off");
    ground_truth = read_tosca_5k_pairs(base, mesh.num_vertices());
    backbone = detect_backbone(extract_skeleton(mesh).skeleton, BackboneOptions::recommended());
  }

  // A full-resolution shape with a dense ground truth (TOSCA-full's .sym), every 10th pair.
  ToscaChain(const std::string& mesh_path, const std::string& sym_path) {
    mesh = read_mesh(shared_data(mesh_path));
    ground_truth =
        pairs_from_map(read_tosca_full_sym(shared_data(sym_path), mesh.num_vertices()), 10);
    backbone = detect_backbone(extract_skeleton(mesh).skeleton, BackboneOptions::recommended());
  }

  SymmetrizeResult run(const SymmetrizeOptions& options = {}) const {
    return symmetrize(mesh, backbone.skeleton, backbone.path, backbone.pairs, options);
  }

  SymmetryMapScore score(double* violation, const SymmetrizeOptions& options = {}) const {
    const SymmetrizeResult r = run(options);
    *violation = r.involution_violation;
    return score_symmetric_map(r.mesh, r.symmetric_map, ground_truth);
  }
};

SymmetryMapScore tosca_score(const std::string& shape, double* violation) {
  return ToscaChain(shape).score(violation);
}

}  // namespace

TEST_CASE("TOSCA: the symmetric map against ground-truth mirror pairs", "[symmetrize][tosca][slow]") {
  // Measured (docs/benchmarks.md, 2026-12-22): ≥ 90% within 0.05 on 11 of the 13 shapes
  // (david0 97.1%, michael0 95.7%, victoria0 96.8%, cat0 98.5%, cat1 94.4%, dog0 97.8%,
  // centaur0 96.1%, horse0 94.9%, horse5 93.8%, wolf1 91.0%, wolf0 90.8%); short of the
  // issue's 90%: david1 85.0%, victoria1 84.9% (81.5% and 83.2% before limb roots got the
  // torso's plane and hands a rigid refinement, 75.0% and 83.2% before the backbone's ends got
  // planes of their own). This asserts the 90% where it holds, the others a little below what
  // they reach, and a near-involution. victoria1: 88.7% since the torso planes' turned starts
  // (2026-12-24; 84.9% before). Since the limb-root bands, the pair swaps and the far pairs'
  // release (2026-12-24, session 23): all 13 isometric shapes at 90% or more (david1 91.2%,
  // victoria1 92.2%; mean 95.0 → 96.9%).
  for (const auto& [shape, within] :
       std::vector<std::pair<std::string, double>>{{"david0", 0.9},
                                                   {"michael0", 0.9},
                                                   {"victoria0", 0.9},
                                                   {"cat0", 0.9},
                                                   {"cat1", 0.9},
                                                   {"dog0", 0.9},
                                                   {"centaur0", 0.9},
                                                   {"horse0", 0.9},
                                                   {"horse5", 0.9},
                                                   {"wolf1", 0.9},
                                                   {"wolf0", 0.9},
                                                   {"david1", 0.9},
                                                   {"victoria1", 0.9},
                                                   // The non-isometric subset (900 pairs each;
                                                   // 2026-12-24, session 24: 99.0%, 98.0%,
                                                   // 76.6%; the gorilla 71.7% before its ends'
                                                   // motion was fitted without their digits
                                                   // and from shifted starts, 68.2% between).
                                                   {"8_man_01", 0.9},
                                                   {"8_woman_01", 0.9},
                                                   {"8_gorilla_01", 0.72}}) {
    double violation = 0;
    const SymmetryMapScore s = tosca_score(shape, &violation);
    WARN(shape << ": " << 100 * s.fraction_within << "% within 0.05, mean " << s.mean_error << ", involution violation "
               << 100 * violation << "%");
    CHECK(violation <= 0.05);
    CHECK(s.fraction_within >= within);
  }
}

TEST_CASE(
    "TOSCA: on the non-isometric gorilla the map keeps geodesics better than the ground truth",
    "[symmetrize][tosca]") {
  // The gorilla is the one TOSCA shape short of the 90% (76.6% by default, 89.0% with
  // --refine-map). Its ground truth comes from correspondences to a template, not from its own
  // surface: as a self-map it distorts geodesic distances 7.6 times as much as david0's does.
  // The refined map distorts them less than that ground truth, so a map closer to it would be
  // a less isometric one (measured 2026-12-24 on 100 of its 900 pairs, on the default output:
  // ground truth 0.0228, default map 0.0211, refined 0.0127; david0: 0.0030 and 0.0032).
  const ToscaChain gorilla("8_gorilla_01");
  SymmetrizeOptions refined;
  refined.refine_map = true;
  const SymmetrizeResult d = gorilla.run(), r = gorilla.run(refined);
  const double truth = geodesic_distortion(d.mesh, gorilla.ground_truth).mean;
  const double ours = geodesic_distortion(d.mesh, d.symmetric_map, gorilla.ground_truth).mean;
  const double ours_refined =
      geodesic_distortion(r.mesh, r.symmetric_map, gorilla.ground_truth).mean;
  WARN("gorilla distortion: ground truth " << truth << ", default map " << ours << ", refined "
                                           << ours_refined);
  CHECK(ours <= truth);
  CHECK(ours_refined <= 0.7 * truth);
  // On an isometric shape our map is about as isometric as the ground truth.
  const ToscaChain david0("david0");
  const SymmetrizeResult e = david0.run();
  const double david_truth = geodesic_distortion(e.mesh, david0.ground_truth).mean;
  const double david_ours = geodesic_distortion(e.mesh, e.symmetric_map, david0.ground_truth).mean;
  WARN("david0 distortion: ground truth " << david_truth << ", default map " << david_ours);
  CHECK(david_ours <= 2 * david_truth);
  CHECK(truth >= 4 * david_truth);
}

TEST_CASE("TOSCA: a head turned on its neck gets a mirror plane of its own",
          "[symmetrize][tosca]") {
  // david1 looks about 45° to the side. The torso's planes are fitted per sixth of the
  // backbone, and its head kept the last one: every head vertex was mirrored to the wrong
  // side of the face (measured 75.0% within 0.05 without the end planes, 81.5% with them).
  double violation = 0, violation_without = 0;
  SymmetrizeOptions without;
  without.end_plane_steps = 0;
  const ToscaChain david1("david1");
  const SymmetryMapScore with_ends = david1.score(&violation);
  const SymmetryMapScore torso_only = david1.score(&violation_without, without);
  CHECK(with_ends.fraction_within >= torso_only.fraction_within + 0.04);
  // The mutual pairs are compared before the far pairs' release, which fills its 3% budget on
  // both (2026-12-24: 3.0% and 2.98%).
  SymmetrizeOptions kept, kept_without = without;
  kept.far_pair_release = kept_without.far_pair_release = 0;
  CHECK(david1.run(kept).involution_violation <= david1.run(kept_without).involution_violation);
  // A shape whose head faces forward keeps its planes: the searched ones fit it worse.
  double v0 = 0, v1 = 0;
  const ToscaChain victoria1("victoria1");
  const SymmetryMapScore straight = victoria1.score(&v0);
  const SymmetryMapScore straight_without = victoria1.score(&v1, without);
  CHECK(straight.fraction_within == straight_without.fraction_within);
}

TEST_CASE("TOSCA: shoulders and hips take the torso's plane where it lands on the surface",
          "[symmetrize][tosca]") {
  // A limb's root belongs to the torso as much as to the limb. Through the limb's frames,
  // which turn with its pose, david1's shoulders and victoria1's hips were mirrored off;
  // across the torso's plane, kept where that image lands nearer the surface on the torso or
  // the partner limb, they are not (measured 2026-12-22: david1 81.5 → 84.7%, victoria1
  // 83.2 → 84.5% within 0.05; the other 11 shapes within −0.4 to +0.1 points).
  SymmetrizeOptions limb_frames_only;
  limb_frames_only.body_plane_limb_root = 0;
  for (const char* shape : {"david1", "victoria1"}) {
    const ToscaChain chain(shape);
    double violation = 0, violation_frames = 0;
    const SymmetryMapScore with_root = chain.score(&violation);
    const SymmetryMapScore frames = chain.score(&violation_frames, limb_frames_only);
    INFO(shape << ": " << 100 * frames.fraction_within << "% -> " << 100 * with_root.fraction_within
               << "%");
    CHECK(with_root.fraction_within >= frames.fraction_within + 0.01);
    CHECK(violation <= 0.05);
  }
  // Chosen per vertex, neighbours took either image and the mixture fitted worse than either
  // alone; now one choice per chain and band of the root region (measured 2026-12-24, session
  // 23, 10 rounds of swaps: david1 90.6 → 91.2%, victoria1 91.8 → 92.0%; before the pair swaps and
  // the far pairs' release 86.1 → 86.7% and 88.7 → 89.4%).
  SymmetrizeOptions per_vertex;
  per_vertex.body_plane_limb_root_bands = 0;
  double gain = 0;
  for (const char* shape : {"david1", "victoria1"}) {
    const ToscaChain chain(shape);
    double v_bands = 0, v_vertex = 0;
    const double bands = chain.score(&v_bands).fraction_within;
    const double vertex = chain.score(&v_vertex, per_vertex).fraction_within;
    INFO(shape << ": per vertex " << 100 * vertex << "%, per band " << 100 * bands << "%");
    CHECK(bands >= vertex);
    gain += bands - vertex;
  }
  CHECK(gain >= 0.005);
}

TEST_CASE("TOSCA: --plausible-map reports no far partners", "[symmetrize][tosca]") {
  // The local pairing rounds pair left-overs with the nearest left-over images however far:
  // on david1 6.3% of the vertices had a reported partner whose image lay beyond max_offset
  // (on victoria1 a block of a foot's vertices was paired with itself). With plausible_map those
  // pairs are undone and their vertices keep their nearest mirror image (measured 2026-12-23: 85.9
  // → 87.6% within 0.05, involution violation 0.7 → 3.6%, the output shape the same). Since the
  // pair swaps and the far pairs' release (2026-12-24, session 23) the default map is the
  // better one (91.2% against 89.8%, with 2.9% far partners left in it): plausible_map is for
  // a map without far partners, not for a higher score.
  const ToscaChain david1("david1");
  const SymmetrizeResult r = symmetrize(david1.mesh, david1.backbone.skeleton, david1.backbone.path,
                                        david1.backbone.pairs);
  SymmetrizeOptions plausible;
  plausible.plausible_map = true;
  const SymmetrizeResult p = symmetrize(david1.mesh, david1.backbone.skeleton, david1.backbone.path,
                                        david1.backbone.pairs, plausible);
  const SymmetryMapScore s = score_symmetric_map(r.mesh, r.symmetric_map, david1.ground_truth);
  const SymmetryMapScore sp = score_symmetric_map(p.mesh, p.symmetric_map, david1.ground_truth);
  WARN("david1: implausible partners "
       << 100 * r.implausible_partners << "% -> " << 100 * p.implausible_partners
       << "%, within 0.05 " << 100 * s.fraction_within << "% -> " << 100 * sp.fraction_within
       << "%, involution violation " << 100 * r.involution_violation << "% -> "
       << 100 * p.involution_violation << "%");
  CHECK(p.mesh.V == r.mesh.V);
  CHECK(r.implausible_partners > 0.02);
  CHECK(p.implausible_partners < 0.1 * r.implausible_partners);
  CHECK(sp.fraction_within >= s.fraction_within - 0.02);
  CHECK(p.involution_violation <= 0.05);
}

TEST_CASE("TOSCA: pair swaps and released far pairs bring the map closer to the ground truth",
          "[symmetrize][tosca]") {
  // The greedy matching takes the cheapest pairs first, and a vertex whose good partners are
  // gone by its turn takes a worse one. Measured 2026-12-24 (session 23) on the 13 isometric
  // shapes, mean within 0.05: 95.1% greedy only, 96.2% with the swaps, 96.9% with the far
  // pairs' release as well; david1 86.7 / 89.8 / 91.2%, victoria1 89.4 / 90.7 / 92.2%
  // (2 rounds of swaps, the default).
  for (const char* shape : {"david1", "victoria1", "horse5"}) {
    INFO(shape);
    const ToscaChain chain(shape);
    SymmetrizeOptions greedy, swapped;
    greedy.pair_swap_rounds = 0;
    greedy.far_pair_release = swapped.far_pair_release = 0;
    const SymmetrizeResult g = chain.run(greedy), w = chain.run(swapped), d = chain.run();
    const double sg =
        score_symmetric_map(g.mesh, g.symmetric_map, chain.ground_truth).fraction_within;
    const double sw =
        score_symmetric_map(w.mesh, w.symmetric_map, chain.ground_truth).fraction_within;
    const double sd =
        score_symmetric_map(d.mesh, d.symmetric_map, chain.ground_truth).fraction_within;
    WARN(shape << ": " << 100 * sg << "% -> " << 100 * sw << "% (swaps) -> " << 100 * sd
               << "% (released), not mutual " << 100 * g.involution_violation << "% / "
               << 100 * w.involution_violation << "% / " << 100 * d.involution_violation << "%");
    // The map only: the averaging's targets come from the local rounds, before either.
    CHECK(w.mesh.V == g.mesh.V);
    CHECK(d.mesh.V == g.mesh.V);
    // A swap keeps every pair a pair.
    CHECK(w.involution_violation == g.involution_violation);
    CHECK(w.implausible_partners <= g.implausible_partners);
    CHECK(sw >= sg + 0.01);
    // The release spends at most its 3% on vertices left one way.
    CHECK(d.involution_violation <= std::max(0.03, w.involution_violation) + 1e-12);
    CHECK(d.involution_violation > w.involution_violation);
    CHECK(sd >= sw + 0.005);
    CHECK(sd >= 0.9);
  }
  // Never beyond max_involution_violation: with 0, a full involution still.
  const ToscaChain david1("david1");
  SymmetrizeOptions full;
  full.max_involution_violation = 0;
  const SymmetrizeResult f = david1.run(full);
  CHECK(f.involution_violation * f.mesh.num_vertices() <= 1.0);
}

TEST_CASE("TOSCA evaluation, all shapes (report)", "[.tosca-eval]") {
  // Every shape of ../shared/data/meshes/tosca_* with a ground truth: the 16 of tosca_5k (their
  // .vts pairs), the wolves again with the dense wolf.sym, and tosca_full's three (every 10th
  // pair of their .sym); by default and with the geodesic map refinement. A table for
  // docs/benchmarks.md.
  std::vector<std::pair<std::string, ToscaChain>> shapes;
  for (const char* shape :
       {"david0", "david1", "michael0", "victoria0", "victoria1", "cat0", "cat1", "dog0",
        "centaur0", "horse0", "horse5", "wolf0", "wolf1", "8_man_01", "8_woman_01", "8_gorilla_01"})
    shapes.emplace_back(std::string("tosca_5k ") + shape, ToscaChain(shape));
  for (const char* wolf : {"wolf0", "wolf1"})
    shapes.emplace_back(
        std::string("tosca_5k ") + wolf + ", wolf.sym (every 10th vertex)",
        ToscaChain(std::string("meshes/tosca_5k/") + wolf + ".off", "meshes/tosca_full/wolf.sym"));
  for (const auto& [mesh, sym] : std::vector<std::pair<std::string, std::string>>{
           {"cat0", "cat"}, {"cat1", "cat"}, {"michael1", "michael"}})
    shapes.emplace_back("tosca_full " + mesh, ToscaChain("meshes/tosca_full/" + mesh + ".off",
                                                         "meshes/tosca_full/" + sym + ".sym"));
  // The distortion columns: how far each map is from preserving geodesic distances, on 100
  // of the ground truth's pairs (`geodesic_distortion`, on the default output), the ground
  // truth's own first.
  SymmetrizeOptions refined;
  refined.refine_map = true;
  std::printf(
      "| shape | pairs | default | violation | --refine-map | violation | distortion: ground "
      "truth | default | refined |\n|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& [name, chain] : shapes) {
    const SymmetrizeResult r0 = chain.run(), r1 = chain.run(refined);
    const SymmetryMapScore s0 = score_symmetric_map(r0.mesh, r0.symmetric_map, chain.ground_truth);
    const SymmetryMapScore s1 = score_symmetric_map(r1.mesh, r1.symmetric_map, chain.ground_truth);
    std::printf("| %s | %d | %.1f%% | %.1f%% | %.1f%% | %.1f%% | %.4f | %.4f | %.4f |\n",
                name.c_str(), s0.pairs_evaluated, 100 * s0.fraction_within,
                100 * r0.involution_violation, 100 * s1.fraction_within,
                100 * r1.involution_violation,
                geodesic_distortion(r0.mesh, chain.ground_truth).mean,
                geodesic_distortion(r0.mesh, r0.symmetric_map, chain.ground_truth).mean,
                geodesic_distortion(r1.mesh, r1.symmetric_map, chain.ground_truth).mean);
    std::fflush(stdout);
  }
}

TEST_CASE("KIDS: the symmetric map is a near-involution that agrees with the ground truth", "[symmetrize][tosca][real][slow]") {
  // The two sides of this 60k-vertex scan are sampled differently: with the pairing rounds
  // among the 8 nearest alone, 12.3% of the vertices were not in mutual pairs (measured
  // 2026-12-14). The wide rounds pair them where a plausible partner exists (4.0%), at a cost
  // of 1.1 points within 0.05 (87.9 → 86.8%, docs/symmetrize.md); augmenting paths then pair
  // more of them (2.8%).
  const SurfaceMesh mesh = read_mesh(shared_data("meshes/kids/0001.isometry.1.off"));
  const std::vector<int> gt = read_tosca_full_sym(shared_data("meshes/kids/sym.txt"), mesh.num_vertices());
  const SkeletonExtractionResult sk = extract_skeleton(mesh);
  const BackboneResult b = detect_backbone(sk.skeleton, BackboneOptions::recommended());
  const SymmetrizeResult d = symmetrize(mesh, b.skeleton, b.path, b.pairs);
  const SymmetryMapScore sd = score_symmetric_map(d.mesh, d.symmetric_map, pairs_from_map(gt, 10));
  WARN("KIDS: " << 100 * sd.fraction_within << "% within 0.05, involution violation "
                << 100 * d.involution_violation << "%");
  CHECK(involution_violation(d.symmetric_map) == Approx(d.involution_violation));
  CHECK(d.involution_violation <= 0.05);
  CHECK(sd.fraction_within >= 0.89);  // 90.2% (2026-12-24, session 23)
  // What the pairing rounds themselves leave over, before the far pairs' release spends its
  // 3% (it spends them all here): the rest of this test.
  SymmetrizeOptions kept;
  kept.far_pair_release = 0;
  const SymmetrizeResult r = symmetrize(mesh, b.skeleton, b.path, b.pairs, kept);
  const SymmetryMapScore s = score_symmetric_map(r.mesh, r.symmetric_map, pairs_from_map(gt, 10));
  CHECK(involution_violation(r.symmetric_map) == Approx(r.involution_violation));
  CHECK(r.involution_violation <= 0.05);
  // 89.4% (88.0% before the chain ends' rigid refinement, 87.0% before the backbone's ends
  // got planes of their own); pairing implausible partners too gave 85.5%.
  CHECK(s.fraction_within >= 0.87);
  // The wide rounds and the augmenting paths complete the reported map only: the averaging's
  // targets, and so the output shape, are those of the local rounds.
  SymmetrizeOptions local = kept;
  local.wide_pairing_rounds = 0;
  local.augmenting_path_pairs = 0;
  const SymmetrizeResult l = symmetrize(mesh, b.skeleton, b.path, b.pairs, local);
  CHECK(l.mesh.V == r.mesh.V);
  CHECK(l.involution_violation > r.involution_violation);
  // The augmenting paths pair a quarter of what the wide rounds leave over (4.1% → 2.8%)
  // and move the pairs along them by a vertex or two: the score stays (87.0% → 86.7%).
  SymmetrizeOptions wide = kept;
  wide.augmenting_path_pairs = 0;
  const SymmetrizeResult w = symmetrize(mesh, b.skeleton, b.path, b.pairs, wide);
  const SymmetryMapScore sw = score_symmetric_map(w.mesh, w.symmetric_map, pairs_from_map(gt, 10));
  CHECK(w.mesh.V == r.mesh.V);
  CHECK(r.involution_violation < 0.8 * w.involution_violation);
  CHECK(s.fraction_within >= sw.fraction_within - 0.01);
}

TEST_CASE(
    "TOSCA: a branch on the mirror plane that the backbone does not run through is mirrored as "
    "centre",
    "[symmetrize][tosca][slow]") {
  // The wolves' snouts and tosca_full cat1's head end in a second end node beside the
  // backbone's: no pair claims that branch, and it had no mirror (its vertices were paired with
  // themselves). Measured 2026-12-24 (within 0.05, every 10th pair of the dense ground truth):
  // wolf0 89.2 → 97.2%, wolf1 89.0 → 94.9%, cat1 83.1 → 94.8%.
  for (const auto& [mesh, sym] : std::vector<std::pair<std::string, std::string>>{
           {"tosca_5k/wolf0", "wolf"}, {"tosca_5k/wolf1", "wolf"}, {"tosca_full/cat1", "cat"}}) {
    INFO(mesh);
    const ToscaChain chain("meshes/" + mesh + ".off", "meshes/tosca_full/" + sym + ".sym");
    SymmetrizeOptions without;
    without.central_branch_ratio = 0;
    const SymmetrizeResult r = chain.run(), r0 = chain.run(without);
    const double s =
        score_symmetric_map(r.mesh, r.symmetric_map, chain.ground_truth).fraction_within;
    const double s0 =
        score_symmetric_map(r0.mesh, r0.symmetric_map, chain.ground_truth).fraction_within;
    WARN(mesh << ": " << r.central_branches << " central branch(es), " << 100 * s0 << "% -> "
              << 100 * s << "% within 0.05, violation " << 100 * r.involution_violation << "%");
    CHECK(r.central_branches >= 1);
    CHECK(r0.central_branches == 0);
    CHECK(s >= 0.93);
    CHECK(s >= s0 + 0.05);
    CHECK(r.involution_violation <= 0.05);
  }
}

TEST_CASE("TOSCA michael1: hands get a rigid refinement onto their partner",
          "[symmetrize][tosca][real][slow]") {
  // A chain's one twist cannot follow a wrist turned on its own, and michael1's hands (a
  // quarter of its 52k vertices) were mirrored off their partner's surface: half of the
  // vertices not in mutual pairs were on the hands (581 of 1,167). Each chain's outer fifth
  // now gets a rigid motion by trimmed ICP onto the partner's surface (measured 2026-12-22:
  // the hands' trimmed mean distance 0.41 → 0.33, 266 of them left over, violation 2.22 →
  // 1.60%, 80.9 → 81.3% within 0.05).
  const ToscaChain michael1("meshes/tosca_full/michael1.off", "meshes/tosca_full/michael.sym");
  // The mutual pairs are compared before the far pairs' release, which spends its 3% on both.
  SymmetrizeOptions kept;
  kept.far_pair_release = 0;
  SymmetrizeOptions rigid_chains = kept;
  rigid_chains.chain_end_rounds = 0;
  double violation = 0, violation_without = 0;
  const SymmetryMapScore s = michael1.score(&violation, kept);
  const SymmetryMapScore s0 = michael1.score(&violation_without, rigid_chains);
  WARN("michael1: violation " << 100 * violation_without << "% -> " << 100 * violation
                              << "%, within 0.05 " << 100 * s0.fraction_within << "% -> "
                              << 100 * s.fraction_within << "%");
  CHECK(violation < 0.85 * violation_without);
  CHECK(s.fraction_within >= s0.fraction_within);
  // The flat, differently posed hands had chosen a twist of -30° for the whole arm chains,
  // which turned the arms' middle 30-40° off the ground truth; a twist must now fit the chain
  // inside its outer end too (measured 2026-12-24: 83.8 -> 87.6% within 0.05).
  CHECK(s.fraction_within >= 0.865);
  // Fingers posed differently fit each other best shifted by a finger, and with them in the
  // fit the hands settled there (a trimmed distance of 0.38 where the ground truth's best
  // rigid motion of the hand has 0.77). The motion is now fitted without the chains' outer
  // tenth, to the palms (measured 2026-12-24, session 24: 88.5 → 91.9% within 0.05; the hands
  // alone 60 → 72%).
  SymmetrizeOptions with_digits;
  with_digits.chain_end_fit_ratio = 1.0;
  const double by_palms = michael1.score(&violation).fraction_within;
  const double by_whole_hands = michael1.score(&violation, with_digits).fraction_within;
  WARN("michael1: the hands' motion fitted with their digits "
       << 100 * by_whole_hands << "%, without " << 100 * by_palms << "%");
  CHECK(by_palms >= 0.90);
  CHECK(by_palms >= by_whole_hands + 0.02);
  // Its one unused branch runs off the chest to one side (reflected across the plane where it
  // joins, it lands 0.37 × its spread from itself, but on the chest): mirrored, not a centre
  // part. Fitting the torso's plane with it cost 1.2 points; mirrored only, it gains 2.5
  // (81.3 → 83.8%, measured 2026-12-24).
  SymmetrizeOptions unmirrored;
  unmirrored.central_branch_ratio = 0;
  const SymmetrizeResult r = michael1.run(), r0 = michael1.run(unmirrored);
  CHECK(r.central_branches == 0);
  CHECK(r.mirrored_branches == 1);
  CHECK(r0.mirrored_branches == 0);
  CHECK(score_symmetric_map(r.mesh, r.symmetric_map, michael1.ground_truth).fraction_within >=
        score_symmetric_map(r0.mesh, r0.symmetric_map, michael1.ground_truth).fraction_within +
            0.015);
}

TEST_CASE("TOSCA: a foot's motion is also sought from shifted starts", "[symmetrize][tosca]") {
  // ICP from a foot's images as they are can stall beside the partner foot: horse5's hooves,
  // the gorilla's feet. Six more starts (shifted by half the images' largest standard
  // deviation along each principal axis) find a lower trimmed distance there, which is kept
  // when lower by more than 10%; a hand's fingers also fit shifted by a finger (david1), but
  // by less (measured 2026-12-24, session 24: horse5 94.8 → 97.3%, the gorilla 68.2 → 76.6%,
  // david1 91.2 → 91.2%; the 13 shapes' mean 96.92 → 97.12%, none lower).
  SymmetrizeOptions unshifted;
  unshifted.chain_end_start_shift = 0;
  for (const auto& [shape, gain] : std::vector<std::pair<std::string, double>>{
           {"horse5", 0.015}, {"8_gorilla_01", 0.04}, {"david1", -0.002}}) {
    const ToscaChain c(shape);
    double violation = 0, violation_unshifted = 0;
    const double shifted = c.score(&violation).fraction_within;
    const double plain = c.score(&violation_unshifted, unshifted).fraction_within;
    WARN(shape << ": " << 100 * plain << "% -> " << 100 * shifted << "% within 0.05");
    CHECK(shifted >= plain + gain);
    CHECK(violation <= 0.05);
  }
}

TEST_CASE("TOSCA: shapes whose limbs are equal stay as symmetric as they were",
          "[symmetrize][tosca]") {
  // TOSCA's shapes are intrinsically symmetric, so symmetrizing them should change little. The
  // limb-length correction used to stretch equal limbs wherever the skeleton's or the surface's
  // length measure was fooled by the pose: michael0's right arm came out 1.77 times as long
  // (its ground-truth asymmetry 0.0050 -> 0.0737), horse0's legs 20% longer on one side (0.0099
  // -> 0.0464), horse5's 0.0103 -> 0.0282. Now a pair is stretched only where the skeleton and
  // the surface agree on the longer side, each round's correction is bounded, and a correction
  // that does not halve the measured difference is undone (docs/symmetrize.md). Measured
  // 2026-12-22: 0.0060, 0.0099, 0.0126 (all figures so far along edge paths, 20 landmarks). With
  // `geodesic_distortion` (2026-12-24): michael0 0.0050 -> 0.0060, horse0 0.0078 -> 0.0080,
  // horse5 0.0088 -> 0.0103.
  for (const char* shape : {"michael0", "horse0", "horse5"}) {
    INFO(shape);
    const ToscaChain chain(shape);
    const SymmetrizeResult r =
        symmetrize(chain.mesh, chain.backbone.skeleton, chain.backbone.path, chain.backbone.pairs);
    // The ground truth's distortion of geodesic distances, on 100 of its pairs.
    const double before = geodesic_distortion(chain.mesh, chain.ground_truth).mean;
    const double after = geodesic_distortion(r.mesh, chain.ground_truth).mean;
    WARN(shape << ": ground-truth asymmetry " << before << " -> " << after);
    CHECK(after <= 1.5 * before);
    // And nothing is pulled out of the shape's bounds.
    const Vec3 lo = chain.mesh.V.colwise().minCoeff(), hi = chain.mesh.V.colwise().maxCoeff();
    const Vec3 lo1 = r.mesh.V.colwise().minCoeff(), hi1 = r.mesh.V.colwise().maxCoeff();
    const double diagonal = (hi - lo).norm();
    CHECK((lo1 - lo).cwiseAbs().maxCoeff() <= 0.03 * diagonal);
    CHECK((hi1 - hi).cwiseAbs().maxCoeff() <= 0.03 * diagonal);
  }
}
