// The skeleton stage on real meshes: correspondence, connectivity, expected limbs,
// proxy fidelity, determinism, and refusal of open meshes.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <functional>
#include <vector>

#include "skelsym/core/exceptions.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/skeleton/extract_skeleton.h"
#include "skelsym/skeleton/key_graph.h"
#include "skelsym/skeleton/mcf_skeleton.h"
#include "skelsym/skeleton/skeleton_paths.h"
#include "support/data_paths.h"
#include "support/tip_labels.h"

using namespace skelsym;
using skelsym::test::shared_data;

namespace {

// Every input vertex is in exactly one node's sample list.
void require_partition(const SkeletonGraph& g, int num_vertices) {
  std::vector<int> count(static_cast<std::size_t>(num_vertices), 0);
  for (const auto& s : g.samples)
    for (const int v : s) {
      REQUIRE(v >= 0);
      REQUIRE(v < num_vertices);
      ++count[static_cast<std::size_t>(v)];
    }
  const auto wrong = std::count_if(count.begin(), count.end(), [](int c) { return c != 1; });
  CHECK(wrong == 0);
}

// Tip labels by extreme regions (support/tip_labels.h).
Vec3 extreme_vertex(const SurfaceMesh& m, const std::function<double(const Vec3&)>& score) {
  return skelsym::test::extreme_region(m, score);
}

// Each labelled tip has its own end node within `tolerance` × bounding-box diagonal.
void require_end_nodes_at(const SkeletonGraph& g, const std::vector<Vec3>& tips, double tolerance,
                          double diagonal) {
  const KeyGraph kg = key_graph(g);
  REQUIRE(kg.end_nodes.size() == tips.size());
  std::vector<char> used(kg.end_nodes.size(), 0);
  for (const Vec3& tip : tips) {
    double best = 1e300;
    std::size_t arg = 0;
    for (std::size_t k = 0; k < kg.end_nodes.size(); ++k) {
      const double d = (g.positions.row(kg.end_nodes[k]).transpose() - tip).norm();
      if (!used[k] && d < best) best = d, arg = k;
    }
    INFO("tip at " << tip.transpose() << ": nearest free end node " << best / diagonal << " × diagonal");
    CHECK(best < tolerance * diagonal);
    used[arg] = 1;
  }
}

struct HumanAxes {
  int up;       // axis pointing from feet to head
  int lateral;  // axis from one hand to the other
};

void check_human(const std::string& file, HumanAxes axes) {
  const SurfaceMesh mesh = read_mesh(shared_data(file));
  const SkeletonExtractionResult r = extract_skeleton(mesh);
  const SkeletonGraph& g = r.skeleton;
  require_partition(g, mesh.num_vertices());
  CHECK(is_connected(g));
  CHECK(key_graph(g).num_loops == 0);
  const double cx = 0.5 * (mesh.V.col(axes.lateral).minCoeff() + mesh.V.col(axes.lateral).maxCoeff());
  const int u = axes.up, l = axes.lateral;
  const std::vector<Vec3> tips = {
      extreme_vertex(mesh, [u](const Vec3& p) { return p(u); }),    // top of the head
      extreme_vertex(mesh, [l](const Vec3& p) { return p(l); }),    // one hand
      extreme_vertex(mesh, [l](const Vec3& p) { return -p(l); }),   // the other hand
      extreme_vertex(mesh, [u, l, cx](const Vec3& p) { return p(l) < cx ? -p(u) : -1e300; }),  // a foot
      extreme_vertex(mesh, [u, l, cx](const Vec3& p) { return p(l) > cx ? -p(u) : -1e300; }),  // the other
  };
  // Tips lie on the surface, end nodes inside: a limb's radius apart at most.
  require_end_nodes_at(g, tips, 0.08, bounding_box_diagonal(mesh.V));
  // SDF known at every end node, positive.
  for (const int e : key_graph(g).end_nodes) {
    REQUIRE(g.sdf.size() == g.num_nodes());
    CHECK(std::isfinite(g.sdf(e)));
    CHECK(g.sdf(e) > 0.0);
  }
}

}  // namespace

TEST_CASE("human figures have a head, two hands and two feet", "[skeleton][extract][slow]") {
  SECTION("homer (y up)") { check_human("meshes/cgal/homer.off", {1, 0}); }
  SECTION("TOSCA david (z up)") { check_human("meshes/tosca_5k/david0.off", {2, 0}); }
  SECTION("TOSCA victoria (z up)") { check_human("meshes/tosca_5k/victoria0.off", {2, 0}); }
}

TEST_CASE("a quadruped has four legs, a head and a tail", "[skeleton][extract][slow]") {
  // TOSCA cat: z up, y from tail to head.
  const SurfaceMesh mesh = read_mesh(shared_data("meshes/tosca_5k/cat0.off"));
  const SkeletonExtractionResult r = extract_skeleton(mesh);
  require_partition(r.skeleton, mesh.num_vertices());
  CHECK(is_connected(r.skeleton));
  const double cx = 0.5 * (mesh.V.col(0).minCoeff() + mesh.V.col(0).maxCoeff());
  const double cy = 0.5 * (mesh.V.col(1).minCoeff() + mesh.V.col(1).maxCoeff());
  auto foot = [&](bool left, bool front) {
    return extreme_vertex(mesh, [=](const Vec3& p) {
      return ((p(0) < cx) == left && (p(1) > cy) == front) ? -p(2) : -1e300;
    });
  };
  const std::vector<Vec3> tips = {
      extreme_vertex(mesh, [](const Vec3& p) { return p(1); }),   // nose
      extreme_vertex(mesh, [](const Vec3& p) { return -p(1); }),  // tail tip
      foot(true, true), foot(false, true), foot(true, false), foot(false, false)};
  require_end_nodes_at(r.skeleton, tips, 0.08, bounding_box_diagonal(mesh.V));
}

TEST_CASE("a genus-3 mesh gives a skeleton with loops, reported", "[skeleton][extract]") {
  const SurfaceMesh mesh = read_mesh(shared_data("meshes/cgal/elephant.off"));
  const SkeletonExtractionResult r = extract_skeleton(mesh);
  require_partition(r.skeleton, mesh.num_vertices());
  CHECK(is_connected(r.skeleton));
  CHECK(key_graph(r.skeleton).num_loops >= 1);
  CHECK(!find_loops(r.skeleton).empty());
}

TEST_CASE("open meshes never reach the contraction", "[skeleton][extract]") {
  // CGAL's own closedness check is compiled out with NDEBUG and the skeleton then comes out
  // silently wrong; ours is plain code and holds in every build type.
  SurfaceMesh open = read_mesh(shared_data("meshes/hsis_rigged/cylinder.obj"));
  CHECK_THROWS_AS(mcf_skeleton(open), InvalidInput);
  // The pipeline repairs it instead (documented): holes filled, every vertex mapped.
  const SkeletonExtractionResult r = extract_skeleton(open);
  CHECK(r.repair.filled_holes >= 1);
  require_partition(r.skeleton, open.num_vertices());
  CHECK(key_graph(r.skeleton).end_nodes.size() == 2);
  // Unless repair may not fill holes that big.
  SkeletonExtractionOptions strict;
  strict.repair.max_hole_diameter = 0.01;
  CHECK_THROWS_AS(extract_skeleton(open, strict), InvalidInput);
}

TEST_CASE("several components fail unless the largest is asked for", "[skeleton][extract]") {
  const SurfaceMesh wolf = read_mesh(shared_data("meshes/hsis_rigged/wolf_clean.obj"));
  CHECK_THROWS_AS(extract_skeleton(wolf), InvalidInput);
  SkeletonExtractionOptions opt;
  opt.repair.keep_largest_component = true;
  const SkeletonExtractionResult r = extract_skeleton(wolf, opt);
  CHECK(is_connected(r.skeleton));
  // Vertices of the dropped components are reported, all others mapped once.
  std::vector<int> count(static_cast<std::size_t>(wolf.num_vertices()), 0);
  for (const auto& s : r.skeleton.samples)
    for (const int v : s) ++count[static_cast<std::size_t>(v)];
  for (const int v : r.unmapped_vertices) count[static_cast<std::size_t>(v)] += 1;
  CHECK(std::all_of(count.begin(), count.end(), [](int c) { return c == 1; }));
  CHECK(r.unmapped_vertices.size() >= 180);  // the 180- and 6-vertex parts (SOURCES.md)
}

TEST_CASE("a decimated proxy keeps the major limbs and a full correspondence", "[skeleton][extract][slow]") {
  // What a proxy does and does not keep (measured in docs/benchmarks.md): its vertices map to
  // the input exactly once each, and each of its end nodes is one of the full-mesh skeleton's
  // limbs; minor branches (armadillo's fingers) may be lost, which is why the proxy is off
  // up to 150k faces.
  const SurfaceMesh mesh = read_mesh(shared_data("meshes/cgal/armadillo.off"));
  SkeletonExtractionOptions full;
  full.proxy_above_faces = 0;
  full.compute_sdf = false;
  SkeletonExtractionOptions proxy = full;
  proxy.proxy_above_faces = 1;  // always
  const SkeletonExtractionResult a = extract_skeleton(mesh, full);
  const SkeletonExtractionResult b = extract_skeleton(mesh, proxy);
  REQUIRE(!a.used_proxy);
  REQUIRE(b.used_proxy);
  CHECK(b.contracted_faces <= proxy.proxy.target_faces);
  require_partition(b.skeleton, mesh.num_vertices());
  CHECK(is_connected(b.skeleton));
  const double diagonal = bounding_box_diagonal(mesh.V);
  const auto full_ends = key_graph(a.skeleton).end_nodes;
  const auto proxy_ends = key_graph(b.skeleton).end_nodes;
  CHECK(proxy_ends.size() >= 7);  // hands, feet, ears, tail (snout and fingers may go)
  for (const int e : proxy_ends) {
    double best = 1e300;
    for (const int f : full_ends) best = std::min(best, (b.skeleton.positions.row(e) - a.skeleton.positions.row(f)).norm());
    CHECK(best < 0.08 * diagonal);
  }
}

TEST_CASE("the skeleton does not depend on the heap's history", "[skeleton][extract]") {
  // CGAL orders edge collapses by address; the same mesh must still give the same skeleton
  // whatever the program allocated before.
  const SurfaceMesh mesh = read_mesh(shared_data("meshes/cgal/cactus.off"));
  const McfResult first = mcf_skeleton(mesh);
  std::vector<std::vector<char>> noise;
  std::srand(7);
  for (int i = 0; i < 20000; ++i) noise.emplace_back(static_cast<std::size_t>(8 + std::rand() % 200));
  for (std::size_t i = 0; i < noise.size(); i += 2) noise[i].clear(), noise[i].shrink_to_fit();
  const McfResult second = mcf_skeleton(mesh);
  CHECK(first.skeleton.positions == second.skeleton.positions);
  CHECK(first.skeleton.edges == second.skeleton.edges);
  CHECK(first.skeleton.samples == second.skeleton.samples);
}
