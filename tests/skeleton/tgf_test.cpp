// The rig skeletons in the shared data as ground-truth topology for the key-graph and path code.

#include <cmath>
#include <string>

#include <catch2/catch.hpp>

#include "skelsym/io/skeleton_io.h"
#include "skelsym/skeleton/key_graph.h"
#include "skelsym/skeleton/prune.h"
#include "skelsym/skeleton/skeleton_paths.h"
#include "support/data_paths.h"

using namespace skelsym;
using skelsym::test::shared_data;

namespace {

void check_tree(const SkeletonGraph& g, const KeyGraph& k) {
  CHECK(is_connected(g));
  CHECK(g.num_edges() == g.num_nodes() - 1);
  CHECK(k.num_loops == 0);
  CHECK(find_loops(g).empty());
  double sum = 0.0;
  for (const Branch& b : k.branches) sum += b.length;
  CHECK(sum == Approx(total_edge_length(g)));
  // A tree has (#key nodes - 1) branches.
  CHECK(k.branches.size() == k.key_nodes.size() - 1);
}

}  // namespace

TEST_CASE("libigl hand rig: five finger chains and the forearm", "[skeleton]") {
  const SkeletonGraph g = read_tgf(shared_data("meshes/libigl/hand.tgf"));
  REQUIRE(g.num_nodes() == 21);
  const KeyGraph k = key_graph(g);
  check_tree(g, k);
  CHECK(k.end_nodes.size() == 6);  // 5 finger tips + the forearm joint
  CHECK(k.junctions == std::vector<int>{1});
  CHECK(k.degree[1] == 6);
  // Fingers: chains of 3-4 bones from the wrist; the forearm is one bone.
  int finger_chains = 0;
  for (const Branch& b : k.branches) finger_chains += b.from == 1 && b.nodes.size() >= 4;
  CHECK(finger_chains == 5);
  CHECK(k.branches.size() == 6);
}

TEST_CASE("libigl elephant rig: four legs and a trunk", "[skeleton]") {
  const SkeletonGraph g = read_tgf(shared_data("meshes/libigl/elephant.tgf"));
  REQUIRE(g.num_nodes() == 25);
  const KeyGraph k = key_graph(g);
  check_tree(g, k);
  CHECK(k.end_nodes.size() == 5);
  CHECK(k.junctions == std::vector<int>{0, 3});

  // Backbone trunk tip → hip: the other hind leg hangs from the hip, the front legs from the
  // shoulder, each in its own sub-tree, at the same joining position per pair.
  const int trunk_tip = 6, hind_left = 19, hind_right = 24, front_a = 10, front_b = 14;
  const auto path = shortest_path(g, trunk_tip, hind_left);
  REQUIRE(path.front() == trunk_tip);
  REQUIRE(path.back() == hind_left);
  const HangingSubtrees h = hanging_subtrees(g, path);
  CHECK(h.end_nodes == std::vector<int>{front_a, front_b, hind_right});
  CHECK(h.joining_node[hind_right] == 0);
  CHECK(h.joining_node[front_a] == 3);
  CHECK(h.joining_node[front_b] == 3);
  CHECK(h.subtree[front_a] != h.subtree[front_b]);
  CHECK(h.along_path_distance(front_a, front_b) == 0.0);
  // Mirror legs have similar l_iP (SIS d_l small).
  const double la = h.distance_to_path[front_a], lb = h.distance_to_path[front_b];
  CHECK(std::abs(la - lb) / (la + lb) < 0.05);
}

TEST_CASE("hsis wolf rig: spine as backbone, legs in mirror pairs", "[skeleton]") {
  const SkeletonGraph g = read_tgf(shared_data("meshes/hsis_rigged/wolf.tgf"));
  REQUIRE(g.num_nodes() == 22);
  const KeyGraph k = key_graph(g);
  check_tree(g, k);
  CHECK(k.end_nodes == std::vector<int>{4, 8, 12, 15, 18, 21});
  CHECK(k.junctions == std::vector<int>{0, 9});
  CHECK(k.branches.size() == 7);

  // The spine end nodes lie on x ≈ 0 (SOURCES.md).
  std::vector<int> spine_ends;
  for (int e : k.end_nodes)
    if (std::abs(g.positions(e, 0)) < 1e-3) spine_ends.push_back(e);
  REQUIRE(spine_ends.size() == 2);
  const auto spine = shortest_path(g, spine_ends[0], spine_ends[1]);
  const HangingSubtrees h = hanging_subtrees(g, spine);
  CHECK(h.num_subtrees == 4);  // four legs
  REQUIRE(h.end_nodes.size() == 4);
  // Pair legs by joining position: each pair shares a joining node and mirrors in x.
  for (int a : h.end_nodes)
    for (int b : h.end_nodes) {
      if (a >= b || h.joining_node[a] != h.joining_node[b]) continue;
      CHECK(h.subtree[a] != h.subtree[b]);
      CHECK(g.positions(a, 0) == Approx(-g.positions(b, 0)).margin(0.05));
      const double la = h.distance_to_path[a], lb = h.distance_to_path[b];
      CHECK(std::abs(la - lb) / (la + lb) < 0.05);
    }

  // A path along a front-leg pair instead: the back legs, tail and head hang from the shoulder
  // junction, and the two back legs share one sub-tree.
  const HangingSubtrees f = hanging_subtrees(g, shortest_path(g, 4, 8));
  CHECK(f.subtree[15] == f.subtree[18]);
  CHECK(f.subtree[12] == f.subtree[15]);
  CHECK(f.subtree[21] != f.subtree[15]);
}

TEST_CASE("every rig skeleton is a connected tree with consistent distances", "[skeleton]") {
  for (const std::string name :
       {"meshes/hsis_rigged/cow.tgf", "meshes/hsis_rigged/cheburashka.tgf",
        "meshes/hsis_rigged/cylinder.tgf", "meshes/libigl/arm.tgf"}) {
    CAPTURE(name);
    const SkeletonGraph g = read_tgf(shared_data(name));
    const KeyGraph k = key_graph(g);
    check_tree(g, k);
    CHECK(k.end_nodes.size() >= 2);
    const Eigen::MatrixXd D = key_node_distances(g, k.key_nodes);
    CHECK((D - D.transpose()).cwiseAbs().maxCoeff() == 0.0);
    for (Eigen::Index i = 0; i < D.rows(); ++i)
      for (Eigen::Index j = 0; j < D.rows(); ++j)
        for (Eigen::Index m = 0; m < D.rows(); ++m) CHECK(D(i, j) <= D(i, m) + D(m, j) + 1e-12);
  }
  const SkeletonGraph cyl = read_tgf(shared_data("meshes/hsis_rigged/cylinder.tgf"));
  CHECK(key_graph(cyl).end_nodes.size() == 2);
}

TEST_CASE("pruning a rig skeleton keeps it connected with at least two end nodes", "[skeleton]") {
  SkeletonGraph g = read_tgf(shared_data("meshes/libigl/hand.tgf"));
  PruneOptions o;
  o.min_branch_length = 10.0;  // everything is "short": only the end-node floor stops it
  const PruneResult r = prune_short_branches(g, o);
  CHECK(r.end_nodes_before == 6);
  CHECK(r.end_nodes_after == 2);
  CHECK(is_connected(g));
  const KeyGraph k = key_graph(g);
  CHECK(k.end_nodes.size() == 2);
  CHECK(k.junctions.empty());
}

TEST_CASE("read_tgf reports missing and malformed files", "[skeleton]") {
  CHECK_THROWS_AS(read_tgf(shared_data("meshes/libigl/no_such_rig.tgf")), IoError);
  CHECK_THROWS_AS(read_tgf(shared_data("meshes/libigl/arm.obj")), IoError);
}
