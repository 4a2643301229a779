#include <algorithm>
#include <cmath>

#include <catch2/catch.hpp>

#include "skeleton/graph_builders.h"
#include "skelsym/core/exceptions.h"
#include "skelsym/skeleton/key_graph.h"
#include "skelsym/skeleton/skeleton_paths.h"

using namespace skelsym;
using skelsym::test::add_chain;
using skelsym::test::make_graph;

namespace {

bool is_edge(const SkeletonGraph& g, int a, int b) {
  for (const auto& e : g.edges)
    if ((e[0] == a && e[1] == b) || (e[0] == b && e[1] == a)) return true;
  return false;
}

// A comb: spine 0..6 along x, teeth of different lengths at spine nodes 1, 3 and 5, and a
// tooth at 3 that forks (two limbs on one sub-tree).
struct Comb {
  SkeletonGraph g;
  int tooth1, tooth5, fork_a, fork_b;
};

Comb make_comb() {
  Comb c;
  c.g = make_graph({Vec3::Zero()}, {});
  add_chain(c.g, 0, Vec3(1, 0, 0), 1.0, 6);  // nodes 1..6
  c.tooth1 = add_chain(c.g, 1, Vec3(0, 1, 0), 0.5, 2);
  c.tooth5 = add_chain(c.g, 5, Vec3(0, -1, 0), 0.5, 3);
  const int stem = add_chain(c.g, 3, Vec3(0, 1, 0), 1.0, 1);
  c.fork_a = add_chain(c.g, stem, Vec3(1, 1, 0), 0.5, 2);
  c.fork_b = add_chain(c.g, stem, Vec3(-1, 1, 0), 0.5, 2);
  return c;
}

}  // namespace

TEST_CASE("geodesic distances along a chain are cumulative edge lengths", "[skeleton]") {
  SkeletonGraph g = make_graph({Vec3::Zero()}, {});
  add_chain(g, 0, Vec3(0, 0, 1), 0.3, 5);
  const ShortestPathTree t = geodesic_distances(g, 2);
  for (int v = 0; v < g.num_nodes(); ++v) CHECK(t.distance[v] == Approx(0.3 * std::abs(v - 2)));
  CHECK(t.parent[2] == -1);
  CHECK(t.parent[3] == 2);
  CHECK(t.parent[1] == 2);
  CHECK_THROWS_AS(geodesic_distances(g, 99), InvalidInput);
}

TEST_CASE("key node distances are symmetric, zero on the diagonal, and metric", "[skeleton]") {
  const Comb c = make_comb();
  const KeyGraph k = key_graph(c.g);
  const Eigen::MatrixXd D = key_node_distances(c.g, k.key_nodes);
  const auto n = D.rows();
  REQUIRE(n == static_cast<Eigen::Index>(k.key_nodes.size()));
  for (Eigen::Index i = 0; i < n; ++i) {
    CHECK(D(i, i) == 0.0);
    for (Eigen::Index j = 0; j < n; ++j) {
      CHECK(D(i, j) == D(j, i));
      if (i != j) CHECK(D(i, j) > 0.0);
      for (Eigen::Index m = 0; m < n; ++m) CHECK(D(i, j) <= D(i, m) + D(m, j) + 1e-12);
      // The distance is the length of the shortest path.
      const auto p = shortest_path(c.g, k.key_nodes[i], k.key_nodes[j]);
      CHECK(path_length(c.g, p) == Approx(D(i, j)).margin(1e-12));
    }
  }
}

TEST_CASE("shortest path endpoints, edges and tie-break", "[skeleton]") {
  SECTION("tree: unique path") {
    const Comb c = make_comb();
    const auto p = shortest_path(c.g, c.tooth1, c.fork_a);
    REQUIRE(p.size() >= 2);
    CHECK(p.front() == c.tooth1);
    CHECK(p.back() == c.fork_a);
    for (std::size_t i = 1; i < p.size(); ++i) CHECK(is_edge(c.g, p[i - 1], p[i]));
    CHECK(shortest_path(c.g, 3, 3) == std::vector<int>{3});
  }
  SECTION("square: equal paths resolved towards the smaller predecessor, every run") {
    const SkeletonGraph g =
        make_graph({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1}, {1, 2}, {2, 3}, {3, 0}});
    const auto p = shortest_path(g, 0, 2);
    CHECK(p == std::vector<int>{0, 1, 2});
    for (int run = 0; run < 5; ++run) CHECK(shortest_path(g, 0, 2) == p);
  }
  SECTION("disconnected: empty path, infinite distance") {
    const SkeletonGraph g = make_graph({{0, 0, 0}, {1, 0, 0}, {5, 0, 0}, {6, 0, 0}}, {{0, 1}, {2, 3}});
    CHECK(shortest_path(g, 0, 3).empty());
    CHECK(std::isinf(geodesic_distances(g, 0).distance[3]));
    CHECK(std::isinf(key_node_distances(g, {0, 3})(0, 1)));
  }
}

TEST_CASE("connected components", "[skeleton]") {
  const SkeletonGraph g = make_graph({{0, 0, 0}, {9, 0, 0}, {1, 0, 0}, {8, 0, 0}, {4, 4, 4}},
                                     {{0, 2}, {1, 3}});
  const ConnectedComponents c = connected_components(g);
  CHECK(c.count == 3);
  CHECK(c.label == std::vector<int>{0, 1, 0, 1, 2});
  CHECK_FALSE(is_connected(g));
  CHECK(is_connected(make_comb().g));
  CHECK(is_connected(skelsym::test::single_node()));
  CHECK_FALSE(is_connected(SkeletonGraph{}));
}

TEST_CASE("hanging sub-trees of a path through a comb", "[skeleton]") {
  const Comb c = make_comb();
  const std::vector<int> spine{0, 1, 2, 3, 4, 5, 6};
  const HangingSubtrees h = hanging_subtrees(c.g, spine);
  CHECK(h.num_subtrees == 3);
  for (int v : spine) {
    CHECK(h.subtree[v] == -1);
    CHECK(h.joining_node[v] == v);
    CHECK(h.distance_to_path[v] == 0.0);
  }
  // Two limbs of the forked tooth share one sub-tree (A.1.a: they may not match each other).
  CHECK(h.subtree[c.fork_a] == h.subtree[c.fork_b]);
  CHECK(h.subtree[c.tooth1] != h.subtree[c.tooth5]);
  CHECK(h.subtree[c.tooth1] != h.subtree[c.fork_a]);
  // Sub-tree ids follow the path.
  CHECK(h.subtree[c.tooth1] == 0);
  CHECK(h.subtree[c.fork_a] == 1);
  CHECK(h.subtree[c.tooth5] == 2);
  CHECK(h.subtree_root == std::vector<int>{1, 3, 5});
  CHECK(h.subtree_anchors[1] == std::vector<int>{3});
  // Joining positions and l_iP.
  CHECK(h.joining_node[c.tooth1] == 1);
  CHECK(h.distance_to_path[c.tooth1] == Approx(1.0));
  CHECK(h.joining_node[c.tooth5] == 5);
  CHECK(h.distance_to_path[c.tooth5] == Approx(1.5));
  CHECK(h.joining_node[c.fork_a] == 3);
  CHECK(h.distance_to_path[c.fork_a] == Approx(2.0));
  CHECK(h.along_path_distance(c.tooth1, c.tooth5) == Approx(4.0));
  CHECK(h.along_path_distance(c.fork_a, c.fork_b) == 0.0);
  CHECK(h.end_nodes == std::vector<int>{c.tooth1, c.tooth5, c.fork_a, c.fork_b});
  CHECK(h.path_arclength.back() == Approx(6.0));

  SECTION("invalid paths") {
    CHECK_THROWS_AS(hanging_subtrees(c.g, {}), InvalidInput);
    CHECK_THROWS_AS(hanging_subtrees(c.g, {0, 2}), InvalidInput);      // no edge 0-2
    CHECK_THROWS_AS(hanging_subtrees(c.g, {0, 1, 0}), InvalidInput);   // repeated node
    CHECK_THROWS_AS(hanging_subtrees(c.g, {0, 1, 99}), InvalidInput);  // out of range
  }
}

TEST_CASE("hanging sub-trees on a graph with a loop join the nearest path node", "[skeleton]") {
  // Path 0-1-2-3 along x; a detour 1-4-5-3 above it with a spur 6 near node 5.
  const SkeletonGraph g = make_graph(
      {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {1, 1, 0}, {3, 1, 0}, {3, 2, 0}},
      {{0, 1}, {1, 2}, {2, 3}, {1, 4}, {4, 5}, {5, 3}, {5, 6}});
  const HangingSubtrees h = hanging_subtrees(g, {0, 1, 2, 3});
  CHECK(h.num_subtrees == 1);
  CHECK(h.subtree_root[0] == 1);
  CHECK(h.subtree_anchors[0] == std::vector<int>{1, 3});
  CHECK(h.joining_node[4] == 1);
  CHECK(h.joining_node[6] == 3);  // 6 → 5 → 3 is shorter than 6 → 5 → 4 → 1
  CHECK(h.distance_to_path[6] == Approx(2.0));
}

TEST_CASE("find_loops returns a cycle basis", "[skeleton]") {
  SECTION("tree: none") { CHECK(find_loops(make_comb().g).empty()); }
  SECTION("two independent cycles and a theta") {
    const SkeletonGraph g = make_graph(
        {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}, {3, 0, 0}, {2.5, 1, 0}, {2.5, -1, 0}},
        {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {1, 4}, {4, 5}, {5, 6}, {6, 4}, {4, 7}, {7, 5}});
    const auto loops = find_loops(g);
    const KeyGraph k = key_graph(g);
    CHECK(static_cast<int>(loops.size()) == k.num_loops);
    CHECK(loops.size() == 3);
    for (const auto& cyc : loops) {
      REQUIRE(cyc.size() >= 3);
      for (std::size_t i = 0; i < cyc.size(); ++i)
        CHECK(is_edge(g, cyc[i], cyc[(i + 1) % cyc.size()]));
      auto sorted = cyc;
      std::sort(sorted.begin(), sorted.end());
      CHECK(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end());
    }
    CHECK(find_loops(g) == loops);  // deterministic
  }
}

TEST_CASE("paths work on planar skeletons", "[skeleton]") {
  SkeletonGraph g = make_graph({{0, 0, 0}, {3, 4, 0}, {3, 0, 0}}, {{0, 1}, {1, 2}});
  g.dimension = 2;
  CHECK(geodesic_distances(g, 0).distance[2] == Approx(9.0));
  CHECK(shortest_path(g, 2, 0) == std::vector<int>{2, 1, 0});
}
