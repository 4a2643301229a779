// Symmetrization (SIS §5) on real meshes and generated figures: what the output keeps, its
// validity, the symmetric map, thickness and length equalization, and bad input.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "skelsym/backbone/backbone.h"
#include "skelsym/core/exceptions.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/skeleton/extract_skeleton.h"
#include "skelsym/symmetrize/symmetrize.h"
#include "support/data_paths.h"
#include "support/figure_generator.h"
#include "support/figure_pairs.h"
#include "support/symmetry_eval.h"

using namespace skelsym;
using namespace skelsym::test;

namespace {

struct Chain {
  SurfaceMesh mesh;
  BackboneResult backbone;
  SymmetrizeResult result;
};

Chain run_chain(const SurfaceMesh& mesh, const SymmetrizeOptions& so = {}) {
  Chain c;
  c.mesh = mesh;
  const SkeletonExtractionResult sk = extract_skeleton(mesh);
  c.backbone = detect_backbone(sk.skeleton, BackboneOptions::recommended());
  c.result = symmetrize(mesh, c.backbone.skeleton, c.backbone.path, c.backbone.pairs, so);
  return c;
}

const LimbMeasure& limb(const std::vector<LimbMeasure>& m, int id) {
  for (const auto& x : m)
    if (x.limb_id == id) return x;
  FAIL("limb " << id << " not measured");
  return m.front();
}

// The image of each left tip under r's map lies on the right limb's tip cap.
void check_left_tips_on_right_tips(const Figure& f, const SymmetrizeResult& r) {
  const LimbSampling ls = sample_limbs(f);
  for (const auto& p : f.pairs) {
    int tip[2] = {-1, -1};
    for (const auto& s : ls.limbs)
      for (int side = 0; side < 2; ++side)
        if (s.limb_id == p[side]) tip[side] = s.tip;
    REQUIRE(tip[0] >= 0);
    REQUIRE(tip[1] >= 0);
    INFO("pair " << p[0] << "/" << p[1]);
    CHECK((r.mesh.V.row(r.symmetric_map[tip[0]]) - r.mesh.V.row(tip[1])).norm() <=
          2.0 * f.limb(p[1])->radius_tip);
  }
}

}  // namespace

TEST_CASE("average mode keeps the input's vertices, faces and attributes", "[symmetrize]") {
  SurfaceMesh mesh = read_mesh(shared_data("meshes/cgal/homer.off"));
  // Texture coordinates and colours must come through untouched.
  mesh.UV = mesh.V.leftCols<2>();
  mesh.FUV = mesh.F;
  mesh.VC = MatX4d::Constant(mesh.num_vertices(), 4, 0.5);
  const Chain c = run_chain(mesh);
  const SurfaceMesh& out = c.result.mesh;
  REQUIRE(out.num_vertices() == mesh.num_vertices());
  CHECK(out.F == mesh.F);
  CHECK(out.UV == mesh.UV);
  CHECK(out.FUV == mesh.FUV);
  CHECK(out.VC == mesh.VC);
  CHECK(out.V.allFinite());
  // It did something: most vertices moved, none far (homer's limbs differ by a few %).
  const Eigen::VectorXd moved = (out.V - mesh.V).rowwise().norm();
  const double diag = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).norm();
  CHECK((moved.array() > 1e-6 * diag).count() > mesh.num_vertices() / 2);
  CHECK(moved.maxCoeff() < 0.1 * diag);
  CHECK(c.result.pairs.size() == 2);
}

TEST_CASE("the same input gives the same output", "[symmetrize]") {
  const SurfaceMesh mesh = read_mesh(shared_data("meshes/cgal/homer.off"));
  const SkeletonExtractionResult sk = extract_skeleton(mesh);
  const BackboneResult b = detect_backbone(sk.skeleton, BackboneOptions::recommended());
  const SymmetrizeResult r1 = symmetrize(mesh, b.skeleton, b.path, b.pairs);
  const SymmetrizeResult r2 = symmetrize(mesh, b.skeleton, b.path, b.pairs);
  CHECK(r1.mesh.V == r2.mesh.V);
  CHECK(r1.symmetric_map == r2.symmetric_map);
}

TEST_CASE("outputs of real meshes are closed manifolds without flipped faces", "[symmetrize][real][slow]") {
  for (const char* file : {"meshes/cgal/homer.off", "meshes/tosca_5k/david0.off", "meshes/tosca_5k/michael0.off",
                           "meshes/tosca_5k/cat0.off", "meshes/tosca_5k/centaur0.off"}) {
    INFO(file);
    const Chain c = run_chain(read_mesh(shared_data(file)));
    const DeformationCheck dc = compare_faces(c.mesh, c.result.mesh);
    CHECK(dc.closed_manifold);
    CHECK(dc.new_degenerate == 0);
    CHECK(dc.flipped == 0);
    CHECK(c.result.involution_violation <= 0.05);
  }
}

TEST_CASE("the other human and animal meshes stay valid where the input was and get no flipped faces", "[symmetrize][real][slow]") {
  // Every human and animal mesh of the shared data whose backbone is detected. CGAL man.off
  // had 16 folds that local smoothing could not open; they are resolved by the fallback to
  // the skinned shape. The armadillos kept 2 and 19 flipped faces while their backbone was
  // wrong (a toe paired with the tail); with the end forks collapsed (docs/skeleton.md) they
  // have none. KIDS 0001 (open, 60k vertices) kept 93 while the fallback was a hard copy of a
  // growing region; blended in, none. The symmetric map is a near-involution on each.
  std::vector<std::string> files = animal_meshes();
  files.push_back("meshes/kids/0001.isometry.1.off");
  for (const std::string& file : files) {
    INFO(file);
    const SurfaceMesh mesh = read_mesh(shared_data(file));
    SkeletonExtractionOptions so;
    so.repair.keep_largest_component = true;  // the HSIS wolf has 3 components
    const SkeletonExtractionResult sk = extract_skeleton(mesh, so);
    const BackboneResult b = detect_backbone(sk.skeleton, BackboneOptions::recommended());
    const SymmetrizeResult r = symmetrize(mesh, b.skeleton, b.path, b.pairs);
    const DeformationCheck before = compare_faces(mesh, mesh), dc = compare_faces(mesh, r.mesh);
    WARN(file << ": " << dc.flipped << " flipped, " << dc.new_degenerate << " new degenerate, involution violation "
              << 100 * r.involution_violation << "%, " << r.untangled_faces << " faces untangled");
    if (before.closed_manifold) CHECK(dc.closed_manifold);
    CHECK(dc.new_degenerate == 0);
    CHECK(dc.flipped == 0);
    // 0.0–4.3% (2026-12-15); without the augmenting paths CGAL man.off, horse.ply and the
    // libigl armadillo had 5.5%, 5.5% and 6.4% (docs/symmetrize.md).
    CHECK(r.involution_violation <= 0.05);
  }
}

TEST_CASE("generated figures: partner limbs get one thickness and closer lengths", "[symmetrize][generated][slow]") {
  // Humans and quadrupeds whose right limbs are 20% longer and 20% thicker than the left,
  // posed independently; measured on the output mesh itself (support/symmetry_eval.h).
  int pairs = 0, figures = 0;
  double worst_thickness = 0, worst_length = 0, mean_length = 0;
  for (std::uint32_t seed = 1; seed <= 4; ++seed)
    for (const bool quadruped : {false, true}) {
      FigureOptions fo = quadruped ? quadruped_preset(seed) : human_preset(seed);
      fo.thickness_asymmetry = 0.2;
      const Figure f = make_figure(fo);
      const Chain c = run_chain(f.mesh);
      REQUIRE(c.result.mesh.num_vertices() == f.mesh.num_vertices());
      REQUIRE(c.result.mesh.F == f.mesh.F);
      if (!solved(f, c.backbone)) continue;  // a backbone miss (issue #3), not ours to judge
      ++figures;
      const LimbSampling ls = sample_limbs(f);
      const auto before = measure_limbs(ls, f.mesh), after = measure_limbs(ls, c.result.mesh);
      for (const auto& p : f.pairs) {
        INFO((quadruped ? "quadruped " : "human ") << seed << " pair " << p[0] << "/" << p[1]);
        const double t0 = limb(before, p[1]).thickness / limb(before, p[0]).thickness;
        const double t1 = limb(after, p[1]).thickness / limb(after, p[0]).thickness;
        const double l0 = limb(before, p[1]).length / limb(before, p[0]).length;
        const double l1 = limb(after, p[1]).length / limb(after, p[0]).length;
        CHECK(t0 > 1.15);                      // the asymmetry is there
        CHECK(std::abs(t1 - 1.0) <= 0.05);     // issue #4: ≤ 5% in mean thickness
        CHECK(std::abs(l1 - 1.0) < std::abs(l0 - 1.0) / 2);  // at least halved
        worst_thickness = std::max(worst_thickness, std::abs(t1 - 1.0));
        worst_length = std::max(worst_length, std::abs(l1 - 1.0));
        mean_length += std::abs(l1 - 1.0);
        ++pairs;
      }
    }
  WARN(figures << " figures solved, " << pairs << " pairs; worst thickness difference " << worst_thickness
               << ", worst length difference " << worst_length << ", mean " << mean_length / std::max(pairs, 1));
  // Measured: the 4 humans are solved; quadrupeds with 20% thicker right legs mostly get the
  // tail paired with a hind leg (backbone detection, issue #3).
  CHECK(figures >= 4);
}

TEST_CASE("the report's tip SDFs show the thickness made equal", "[symmetrize][generated]") {
  // Right limbs 20% thicker: each pair's mean SDF of the tip regions (the report's
  // sdf_before / sdf_after) differs by about that before and by a few percent after. The
  // output's values are measured with the input's ray-casting tree, refitted (measured
  // 2026-12-23 on the 8 figures of the test above: 18-23% before, at most 4.0% after).
  for (std::uint32_t seed = 1; seed <= 2; ++seed) {
    FigureOptions fo = human_preset(seed);
    fo.thickness_asymmetry = 0.2;
    const Figure f = make_figure(fo);
    const Chain c = run_chain(f.mesh);
    REQUIRE(solved(f, c.backbone));
    REQUIRE(!c.result.pairs.empty());
    for (const PairMeasure& m : c.result.pairs) {
      INFO("human " << seed << ": " << m.sdf_a_before << " / " << m.sdf_b_before << " -> "
                    << m.sdf_a_after << " / " << m.sdf_b_after);
      CHECK(std::abs(std::log(m.sdf_b_before / m.sdf_a_before)) > std::log(1.15));
      CHECK(std::abs(std::log(m.sdf_b_after / m.sdf_a_after)) < std::log(1.05));
      // Each side moved towards the other: the thin one thicker, the thick one thinner.
      CHECK((m.sdf_a_after - m.sdf_a_before) * (m.sdf_b_before - m.sdf_a_before) > 0);
      CHECK((m.sdf_b_after - m.sdf_b_before) * (m.sdf_a_before - m.sdf_b_before) > 0);
    }
  }
}

TEST_CASE("generated figures with 10 and 30 percent asymmetry get one thickness and closer lengths", "[symmetrize][generated][slow]") {
  // The range: right limbs 10% or 30% longer and thicker. Measured (seeds 1-2, 4 solved
  // figures each): thickness within 0.7%; lengths 10% apart end up 0.6-5.7% apart (one leg
  // pair overshoots to -5.7%), 30% apart 1.5-6.1% apart (docs/symmetrize.md).
  int figures = 0;
  for (const double asymmetry : {0.1, 0.3})
    for (std::uint32_t seed = 1; seed <= 2; ++seed)
      for (const bool quadruped : {false, true}) {
        FigureOptions fo = quadruped ? quadruped_preset(seed) : human_preset(seed);
        fo.length_asymmetry = fo.thickness_asymmetry = asymmetry;
        const Figure f = make_figure(fo);
        const Chain c = run_chain(f.mesh);
        REQUIRE(c.result.mesh.num_vertices() == f.mesh.num_vertices());
        REQUIRE(c.result.mesh.F == f.mesh.F);
        if (!solved(f, c.backbone)) continue;
        ++figures;
        const LimbSampling ls = sample_limbs(f);
        const auto before = measure_limbs(ls, f.mesh), after = measure_limbs(ls, c.result.mesh);
        for (const auto& p : f.pairs) {
          INFO(asymmetry << (quadruped ? " quadruped " : " human ") << seed << " pair " << p[0] << "/" << p[1]);
          const double t1 = limb(after, p[1]).thickness / limb(after, p[0]).thickness;
          const double l0 = limb(before, p[1]).length / limb(before, p[0]).length;
          const double l1 = limb(after, p[1]).length / limb(after, p[0]).length;
          CHECK(std::abs(t1 - 1.0) <= 0.05);                  // issue #4: ≤ 5% in mean thickness
          CHECK(std::abs(l1 - 1.0) < std::abs(l0 - 1.0));     // closer (the 2% is not met)
        }
      }
  CHECK(figures >= 6);  // measured: 8 of 8 (4 per asymmetry)
}

TEST_CASE("generated figures: equal limbs stay as they were", "[symmetrize][generated][slow]") {
  int figures = 0;
  for (std::uint32_t seed = 1; seed <= 4; ++seed)
    for (const bool quadruped : {false, true}) {
      FigureOptions fo = quadruped ? quadruped_preset(seed) : human_preset(seed);
      fo.length_asymmetry = 0.0;
      fo.pose_angle_deg = 20.0;
      const Figure f = make_figure(fo);
      const Chain c = run_chain(f.mesh);
      if (!solved(f, c.backbone)) continue;
      ++figures;
      const LimbSampling ls = sample_limbs(f);
      const auto before = measure_limbs(ls, f.mesh), after = measure_limbs(ls, c.result.mesh);
      for (const auto& b : before) {
        if (b.length <= 0) continue;  // the head is too short to measure
        INFO((quadruped ? "quadruped " : "human ") << seed << " limb " << b.limb_id);
        // Issue #4: within 1%. Measured (seeds 1-4): humans up to 0.18% in length and 0.50%
        // in thickness, quadrupeds 0.34% / 0.78%; with the Cartesian mean's direction
        // (radial_only off) 0.8% / 1.4% and 1.3% / 3.3% (docs/symmetrize.md).
        CHECK(std::abs(limb(after, b.limb_id).length / b.length - 1.0) <= 0.01);
        if (b.thickness > 0) CHECK(std::abs(limb(after, b.limb_id).thickness / b.thickness - 1.0) <= 0.01);
      }
    }
  CHECK(figures >= 6);  // measured: all 8 solved
}

TEST_CASE("an exactly symmetric figure keeps its shape and gets its exact mirror map",
          "[symmetrize][generated][slow]") {
  // Unposed figures with no asymmetry, meshed alike on both sides (mirror_symmetric_grid):
  // every vertex has a vertex at its mirror image, a ground truth per vertex. Measured
  // 2026-12-23 (seeds 1–4): the map pairs 91.5–99.8% of the vertices within 2 edge lengths of
  // their exact mirror (56–86% exactly), 0–0.4% not mutual, 0–1.2% far partners; the output
  // moves the vertices by 0.02–0.40 edge lengths on average, at most 1.9.
  for (const bool quadruped : {false, true})
    for (const std::uint32_t seed : {1u, 2u}) {
      FigureOptions o = quadruped ? quadruped_preset(seed) : human_preset(seed);
      o.length_asymmetry = o.thickness_asymmetry = 0.0;
      o.pose_angle_deg = 0.0;
      o.mirror_symmetric_grid = true;
      const Figure f = make_figure(o);
      const int n = f.mesh.num_vertices();
      INFO((quadruped ? "quadruped " : "human ") << seed << ", " << n << " vertices");
      // The exact mirror of each vertex, to far below an edge length.
      const std::vector<int> exact = mirror_vertices(f.mesh, 1e-9 * f.size);
      REQUIRE(std::count(exact.begin(), exact.end(), -1) == 0);
      const Chain c = run_chain(f.mesh);
      REQUIRE(solved(f, c.backbone));
      double edge = 0;
      for (int i = 0; i < f.mesh.num_faces(); ++i)
        for (int k = 0; k < 3; ++k)
          edge += (f.mesh.V.row(f.mesh.F(i, k)) - f.mesh.V.row(f.mesh.F(i, (k + 1) % 3))).norm();
      edge /= 3.0 * f.mesh.num_faces();
      int near = 0;
      double moved = 0;
      for (int v = 0; v < n; ++v) {
        const int m = c.result.symmetric_map[static_cast<std::size_t>(v)];
        near += (f.mesh.V.row(m) - f.mesh.V.row(exact[static_cast<std::size_t>(v)])).norm() <=
                2.0 * edge;
        moved = std::max(moved, (c.result.mesh.V.row(v) - f.mesh.V.row(v)).norm());
      }
      WARN((quadruped ? "quadruped " : "human ")
           << seed << ": " << 100.0 * near / n
           << "% within 2 edges of the exact mirror, moved at most " << moved / edge
           << " edge lengths");
      CHECK(near >= 0.95 * n);
      CHECK(moved <= 2.5 * edge);
      CHECK(c.result.involution_violation <= 0.01);
      CHECK(c.result.implausible_partners <= 0.01);
    }
}

TEST_CASE("the symmetric map is a near-involution that maps left tips to right tips", "[symmetrize][generated]") {
  FigureOptions fo = human_preset(3);
  const Figure f = make_figure(fo);
  const Chain c = run_chain(f.mesh);
  REQUIRE(solved(f, c.backbone));
  const std::vector<int>& m = c.result.symmetric_map;
  REQUIRE(static_cast<int>(m.size()) == f.mesh.num_vertices());
  CHECK(involution_violation(m) <= 0.05);
  check_left_tips_on_right_tips(f, c.result);
}

TEST_CASE(
    "where one side has more vertices, the map stays an involution up to max_involution_violation",
    "[symmetrize][generated]") {
  // Right limbs 20% longer and thicker have about 44% more surface, and so more vertices, than
  // the left ones: no involution of plausible pairs exists. Left alone (a fraction of 1), the
  // surplus stays one way (measured 5.0-5.9% on these two); by default it is paired among
  // itself until 5% are left, at 0 until none is. The output shape does not depend on it.
  // The pair swaps and the far pairs' release, which come after and move other pairs too, are
  // off here: this is the surplus pairing's own property (they have tests of their own).
  for (const bool quadruped : {false, true}) {
    FigureOptions fo = quadruped ? quadruped_preset(2) : human_preset(2);
    fo.length_asymmetry = 0.2, fo.thickness_asymmetry = 0.2;
    const Figure f = make_figure(fo);
    const int n = f.mesh.num_vertices();
    INFO((quadruped ? "quadruped 2, " : "human 2, ") << n << " vertices");
    const SkeletonExtractionResult sk = extract_skeleton(f.mesh);
    const BackboneResult b = detect_backbone(sk.skeleton, BackboneOptions::recommended());
    REQUIRE(solved(f, b));
    auto run = [&](double fraction) {
      SymmetrizeOptions o;
      o.max_involution_violation = fraction;
      o.pair_swap_rounds = 0;
      o.far_pair_release = 0;
      return symmetrize(f.mesh, b.skeleton, b.path, b.pairs, o);
    };
    const SymmetrizeResult loose = run(1.0), capped = run(0.05), full = run(0.0);
    WARN((quadruped ? "quadruped" : "human")
         << " 2: not mutual " << 100 * loose.involution_violation << "% -> "
         << 100 * capped.involution_violation << "% / " << 100 * full.involution_violation
         << "%, far partners " << 100 * loose.implausible_partners << "% -> "
         << 100 * capped.implausible_partners << "% / " << 100 * full.implausible_partners << "%");
    CHECK(loose.involution_violation > 0.05);
    CHECK(capped.involution_violation <= 0.05);
    CHECK(involution_violation(capped.symmetric_map) == capped.involution_violation);
    CHECK(full.involution_violation * n <= 1.0);
    // Only the left-overs change partner, and the cheapest pairs go first: no more far
    // partners than vertices paired.
    int changed = 0;
    for (int v = 0; v < n; ++v) changed += capped.symmetric_map[v] != loose.symmetric_map[v];
    CHECK(changed <= std::lround((loose.involution_violation - capped.involution_violation) * n));
    CHECK(capped.implausible_partners - loose.implausible_partners <=
          loose.involution_violation - capped.involution_violation + 1e-12);
    CHECK(capped.mesh.V == loose.mesh.V);
    CHECK(full.mesh.V == loose.mesh.V);
    check_left_tips_on_right_tips(f, capped);
  }
}

TEST_CASE("symmetrize does not depend on the number of threads", "[symmetrize]") {
  // The bone weights, SDF rays, torso bins, chain twists, reflection, vertex correspondence and
  // averaging targets run on worker threads, and with more than one thread the twists run
  // beside the planes and the reported map's wide rounds beside the deformation; each writes
  // per-item results, so the output must be the same bits for any count.
  // The CGAL camel reaches every threaded part (an unpaired branch is tested on the refined
  // torso plane before it is kept).
  const SurfaceMesh mesh = read_mesh(shared_data("meshes/cgal/camel.off"));
  const SkeletonExtractionResult sk = extract_skeleton(mesh);
  const BackboneResult b = detect_backbone(sk.skeleton, BackboneOptions::recommended());
  SymmetrizeOptions one;
  one.threads = 1;
  const SymmetrizeResult r1 = symmetrize(mesh, b.skeleton, b.path, b.pairs, one);
  REQUIRE(!r1.pairs.empty());
  for (const int threads : {2, 3}) {
    INFO(threads << " threads");
    SymmetrizeOptions o;
    o.threads = threads;
    const SymmetrizeResult r = symmetrize(mesh, b.skeleton, b.path, b.pairs, o);
    CHECK(r.mesh.V == r1.mesh.V);
    CHECK(r.symmetric_map == r1.symmetric_map);
    CHECK(r.involution_violation == r1.involution_violation);
    CHECK(r.constrained_vertices == r1.constrained_vertices);
    REQUIRE(r.pairs.size() == r1.pairs.size());
    for (std::size_t k = 0; k < r.pairs.size(); ++k) {
      // Same bits (NaN where a region had no value on both).
      auto same = [](double x, double y) { return (std::isnan(x) && std::isnan(y)) || x == y; };
      CHECK(same(r.pairs[k].sdf_a_before, r1.pairs[k].sdf_a_before));
      CHECK(same(r.pairs[k].sdf_b_after, r1.pairs[k].sdf_b_after));
    }
  }
}

TEST_CASE("symmetrize refuses bad input with a message", "[symmetrize]") {
  const SurfaceMesh mesh = read_mesh(shared_data("meshes/cgal/homer.off"));
  const SkeletonExtractionResult sk = extract_skeleton(mesh);
  const BackboneResult b = detect_backbone(sk.skeleton, BackboneOptions::recommended());
  SurfaceMesh empty;
  CHECK_THROWS_AS(symmetrize(empty, b.skeleton, b.path, b.pairs), InvalidInput);
  SurfaceMesh nan = mesh;
  nan.V(3, 1) = std::nan("");
  CHECK_THROWS_AS(symmetrize(nan, b.skeleton, b.path, b.pairs), InvalidInput);
  SurfaceMesh bad_index = mesh;
  bad_index.F(0, 0) = mesh.num_vertices();
  CHECK_THROWS_AS(symmetrize(bad_index, b.skeleton, b.path, b.pairs), InvalidInput);
  // A skeleton of a larger mesh (samples out of range).
  const SurfaceMesh small = read_mesh(shared_data("meshes/cgal/cactus.off"));
  CHECK_THROWS_AS(symmetrize(small, b.skeleton, b.path, b.pairs), InvalidInput);
  // No pairs, a backbone that is not a path, a pair naming a backbone node.
  CHECK_THROWS_AS(symmetrize(mesh, b.skeleton, b.path, {}), InvalidInput);
  std::vector<int> broken = b.path;
  std::swap(broken.front(), broken.back());
  CHECK_THROWS_AS(symmetrize(mesh, b.skeleton, broken, b.pairs), InvalidInput);
  std::vector<EndNodePair> wrong = b.pairs;
  wrong[0].a_node = b.path[1];
  CHECK_THROWS_AS(symmetrize(mesh, b.skeleton, b.path, wrong), InvalidInput);
  // Options out of range: the ends' fit must reach beyond where the end starts.
  for (const double fit : {0.8, 0.5, 1.01, std::nan("")}) {
    SymmetrizeOptions o;
    o.chain_end_fit_ratio = fit;
    INFO("chain_end_fit_ratio " << fit);
    CHECK_THROWS_AS(symmetrize(mesh, b.skeleton, b.path, b.pairs, o), InvalidInput);
  }
  for (const double shift : {-0.5, std::nan(""), std::numeric_limits<double>::infinity()}) {
    SymmetrizeOptions o;
    o.chain_end_start_shift = shift;
    INFO("chain_end_start_shift " << shift);
    CHECK_THROWS_AS(symmetrize(mesh, b.skeleton, b.path, b.pairs, o), InvalidInput);
  }
}
