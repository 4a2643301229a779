#include <catch2/catch.hpp>

#include "skeleton/graph_builders.h"
#include "skelsym/core/exceptions.h"
#include "skelsym/skeleton/key_graph.h"
#include "skelsym/skeleton/skeleton_paths.h"

using namespace skelsym;
using skelsym::test::add_chain;
using skelsym::test::make_graph;

namespace {

// Every edge on exactly one branch, branch lengths sum to the edge total, branch ends are key
// nodes (or the pure-cycle start), interiors have degree 2.
void check_invariants(const SkeletonGraph& g, const KeyGraph& k) {
  double sum = 0.0;
  std::size_t edges_on_branches = 0;
  for (std::size_t b = 0; b < k.branches.size(); ++b) {
    const Branch& br = k.branches[b];
    REQUIRE(br.nodes.size() >= 2);
    CHECK(br.nodes.front() == br.from);
    CHECK(br.nodes.back() == br.to);
    CHECK(br.length == Approx(path_length(g, br.nodes)));
    for (std::size_t i = 1; i + 1 < br.nodes.size(); ++i) {
      CHECK(k.degree[br.nodes[i]] == 2);
      CHECK(k.node_branch[br.nodes[i]] == static_cast<int>(b));
    }
    sum += br.length;
    edges_on_branches += br.nodes.size() - 1;
  }
  CHECK(edges_on_branches == g.edges.size());
  CHECK(sum == Approx(total_edge_length(g)));
  CHECK(k.total_length == Approx(total_edge_length(g)));
  CHECK(k.num_loops == g.num_edges() - g.num_nodes() + k.num_components);
  CHECK(std::is_sorted(k.key_nodes.begin(), k.key_nodes.end()));
  CHECK(k.key_nodes.size() == k.end_nodes.size() + k.junctions.size());
}

}  // namespace

TEST_CASE("key graph of a Y-shaped tree", "[skeleton]") {
  SkeletonGraph g = make_graph({Vec3::Zero()}, {});
  const int a = add_chain(g, 0, Vec3(1, 0, 0), 0.5, 4);
  const int b = add_chain(g, 0, Vec3(-1, 1, 0), 0.25, 3);
  const int c = add_chain(g, 0, Vec3(0, -1, 0), 1.0, 2);
  const KeyGraph k = key_graph(g);
  check_invariants(g, k);
  CHECK(k.end_nodes == std::vector<int>{a, b, c});
  CHECK(k.junctions == std::vector<int>{0});
  CHECK(k.key_nodes == std::vector<int>{0, a, b, c});
  REQUIRE(k.branches.size() == 3);
  // Ordered by from, then by the first node after from.
  CHECK(k.branches[0].from == 0);
  CHECK(k.branches[0].to == a);
  CHECK(k.branches[0].length == Approx(2.0));
  CHECK(k.branches[1].to == b);
  CHECK(k.branches[1].length == Approx(0.75));
  CHECK(k.branches[2].to == c);
  CHECK(k.num_loops == 0);
  CHECK(k.num_components == 1);
}

TEST_CASE("key graph keeps direct edges between key nodes as branches", "[skeleton]") {
  const SkeletonGraph g = make_graph({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
                                     {{0, 1}, {0, 2}, {0, 3}});
  const KeyGraph k = key_graph(g);
  check_invariants(g, k);
  REQUIRE(k.branches.size() == 3);
  for (const Branch& b : k.branches) CHECK(b.nodes.size() == 2);
}

TEST_CASE("key graph of degenerate graphs", "[skeleton]") {
  SECTION("single node") {
    const KeyGraph k = key_graph(skelsym::test::single_node());
    CHECK(k.isolated_nodes == std::vector<int>{0});
    CHECK(k.key_nodes.empty());
    CHECK(k.branches.empty());
    CHECK(k.num_components == 1);
    CHECK(k.num_loops == 0);
  }
  SECTION("empty graph") {
    const KeyGraph k = key_graph(SkeletonGraph{});
    CHECK(k.num_components == 0);
    CHECK(k.branches.empty());
  }
  SECTION("a single edge") {
    const SkeletonGraph g = make_graph({{0, 0, 0}, {1, 0, 0}}, {{0, 1}});
    const KeyGraph k = key_graph(g);
    check_invariants(g, k);
    CHECK(k.end_nodes == std::vector<int>{0, 1});
    REQUIRE(k.branches.size() == 1);
    CHECK(k.branches[0].from == 0);
    CHECK(k.branches[0].to == 1);
  }
  SECTION("pure cycle: one loop, one branch from the smallest node back to itself") {
    const SkeletonGraph g = make_graph({{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}, {0.5, -0.5, 0}},
                                       {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 0}});
    const KeyGraph k = key_graph(g);
    check_invariants(g, k);
    CHECK(k.key_nodes.empty());
    CHECK(k.num_loops == 1);
    REQUIRE(k.branches.size() == 1);
    CHECK(k.branches[0].from == 0);
    CHECK(k.branches[0].to == 0);
    CHECK(k.branches[0].nodes == std::vector<int>{0, 1, 2, 3, 4, 0});
  }
  SECTION("isolated nodes beside a chain") {
    const SkeletonGraph g = make_graph({{0, 0, 0}, {5, 5, 5}, {1, 0, 0}, {2, 0, 0}, {9, 9, 9}},
                                       {{0, 2}, {2, 3}});
    const KeyGraph k = key_graph(g);
    check_invariants(g, k);
    CHECK(k.isolated_nodes == std::vector<int>{1, 4});
    CHECK(k.end_nodes == std::vector<int>{0, 3});
    CHECK(k.num_components == 3);
    REQUIRE(k.branches.size() == 1);
    CHECK(k.branches[0].nodes == std::vector<int>{0, 2, 3});
  }
}

TEST_CASE("key graph with loops", "[skeleton]") {
  SECTION("two junctions joined by two chains (theta) with spurs") {
    const SkeletonGraph g = make_graph(
        {{0, 0, 0}, {2, 0, 0}, {1, 1, 0}, {1, -1, 0}, {-1, 0, 0}, {3, 0, 0}},
        {{0, 2}, {2, 1}, {0, 3}, {3, 1}, {0, 4}, {1, 5}});
    const KeyGraph k = key_graph(g);
    check_invariants(g, k);
    CHECK(k.junctions == std::vector<int>{0, 1});
    CHECK(k.num_loops == 1);
    REQUIRE(k.branches.size() == 4);
    CHECK(k.branches[0].nodes == std::vector<int>{0, 2, 1});
    CHECK(k.branches[1].nodes == std::vector<int>{0, 3, 1});
    CHECK(k.branches[2].nodes == std::vector<int>{0, 4});
    CHECK(k.branches[3].nodes == std::vector<int>{1, 5});
  }
  SECTION("lollipop: a loop through one junction is listed once") {
    const SkeletonGraph g = make_graph({{-1, 0, 0}, {0, 0, 0}, {1, 1, 0}, {2, 0, 0}, {1, -1, 0}},
                                       {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 1}});
    const KeyGraph k = key_graph(g);
    check_invariants(g, k);
    CHECK(k.junctions == std::vector<int>{1});
    CHECK(k.end_nodes == std::vector<int>{0});
    CHECK(k.num_loops == 1);
    REQUIRE(k.branches.size() == 2);
    CHECK(k.branches[0].nodes == std::vector<int>{0, 1});
    CHECK(k.branches[1].nodes == std::vector<int>{1, 2, 3, 4, 1});
  }
}

TEST_CASE("key graph works on planar skeletons", "[skeleton]") {
  SkeletonGraph g = make_graph({Vec3::Zero()}, {});
  g.dimension = 2;
  add_chain(g, 0, Vec3(1, 0, 0), 1.0, 3);
  add_chain(g, 0, Vec3(-1, 0, 0), 1.0, 3);
  add_chain(g, 0, Vec3(0, 1, 0), 1.0, 2);
  const KeyGraph k = key_graph(g);
  check_invariants(g, k);
  CHECK(k.end_nodes.size() == 3);
}

TEST_CASE("key graph rejects malformed graphs", "[skeleton]") {
  SkeletonGraph g = make_graph({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 1}, {1, 2}});
  SECTION("self-loop") {
    g.edges.push_back({2, 2});
    CHECK_THROWS_AS(key_graph(g), InvalidInput);
  }
  SECTION("duplicate edge in the other orientation") {
    g.edges.push_back({1, 0});
    CHECK_THROWS_AS(key_graph(g), InvalidInput);
  }
  SECTION("edge to a missing node") {
    g.edges.push_back({1, 7});
    CHECK_THROWS_AS(key_graph(g), InvalidInput);
  }
  SECTION("NaN position") {
    g.positions(1, 1) = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_AS(key_graph(g), InvalidInput);
  }
  SECTION("2D skeleton with z != 0") {
    g.dimension = 2;
    g.positions(2, 2) = 0.5;
    CHECK_THROWS_AS(key_graph(g), InvalidInput);
  }
  SECTION("sample shared by two nodes") {
    g.samples = {{0, 1}, {1}, {2}};
    CHECK_THROWS_AS(key_graph(g), InvalidInput);
  }
}
