#include <algorithm>
#include <cmath>
#include <numeric>

#include <catch2/catch.hpp>

#include "skeleton/graph_builders.h"
#include "skelsym/core/exceptions.h"
#include "skelsym/core/normalization.h"
#include "skelsym/skeleton/key_graph.h"
#include "skelsym/skeleton/prune.h"
#include "skelsym/skeleton/skeleton_paths.h"

using namespace skelsym;
using skelsym::test::add_chain;
using skelsym::test::identity_samples;
using skelsym::test::make_graph;

namespace {

// Every original sample still belongs to exactly one node, and lists are sorted.
void check_sample_partition(const SkeletonGraph& g, int num_samples) {
  REQUIRE(g.has_samples());
  std::vector<int> all;
  for (const auto& s : g.samples) {
    CHECK(std::is_sorted(s.begin(), s.end()));
    all.insert(all.end(), s.begin(), s.end());
  }
  std::sort(all.begin(), all.end());
  std::vector<int> expected(static_cast<std::size_t>(num_samples));
  std::iota(expected.begin(), expected.end(), 0);
  CHECK(all == expected);
}

// A spine of 20 unit steps along x with two long limbs (length 6) and short spurs of lengths
// 0.3, 0.5, 0.7 (the bounding-box diagonal is ≈ 23.3, 5% of it ≈ 1.17).
struct Figure {
  SkeletonGraph g;
  int limb_a, limb_b, spur03, spur05, spur07;
};

Figure make_figure() {
  Figure f;
  f.g = make_graph({Vec3::Zero()}, {});
  add_chain(f.g, 0, Vec3(1, 0, 0), 1.0, 20);  // 1..20
  f.limb_a = add_chain(f.g, 5, Vec3(0, 1, 0), 1.0, 6);
  f.limb_b = add_chain(f.g, 5, Vec3(0, -1, 0), 1.0, 6);
  f.spur05 = add_chain(f.g, 10, Vec3(0, 1, 0), 0.25, 2);
  f.spur03 = add_chain(f.g, 14, Vec3(0, 0, 1), 0.1, 3);
  f.spur07 = add_chain(f.g, 17, Vec3(0, -1, 0), 0.35, 2);
  identity_samples(f.g);
  f.g.radius.setLinSpaced(f.g.num_nodes(), 0.0, 1.0);
  f.g.sdf = Eigen::VectorXd::Constant(f.g.num_nodes(), std::nan(""));
  f.g.sdf[f.limb_a] = 0.25;
  return f;
}

}  // namespace

TEST_CASE("pruning removes exactly the short spurs, shortest first", "[skeleton]") {
  Figure f = make_figure();
  const SkeletonGraph before = f.g;
  const int n0 = before.num_nodes();
  const PruneResult r = prune_short_branches(f.g);
  CHECK(r.applied);
  CHECK(r.threshold == Approx(0.05 * bounding_box_diagonal(before.positions)));
  CHECK(r.end_nodes_before == 7);
  CHECK(r.end_nodes_after == 4);
  REQUIRE(r.removed_branches.size() == 3);
  CHECK(r.removed_branches[0].from == f.spur03);
  CHECK(r.removed_branches[0].to == 14);
  CHECK(r.removed_branches[1].from == f.spur05);
  CHECK(r.removed_branches[2].from == f.spur07);
  CHECK(r.removed_nodes.size() == 7);
  CHECK(f.g.num_nodes() == n0 - 7);

  // Connected, no key node lost but the spurs' ends, the junctions they hung from gone.
  CHECK(is_connected(f.g));
  const KeyGraph k = key_graph(f.g);
  CHECK(k.end_nodes.size() == 4);
  CHECK(k.junctions.size() == 1);
  CHECK(k.total_length == Approx(20.0 + 12.0));

  // Renumbering is compact and order-preserving; positions, radius, sdf follow their nodes.
  int expect = 0;
  for (int v = 0; v < n0; ++v) {
    const bool removed = std::binary_search(r.removed_nodes.begin(), r.removed_nodes.end(), v);
    if (removed) {
      CHECK(r.old_to_new[v] == -1);
      continue;
    }
    REQUIRE(r.old_to_new[v] == expect);
    CHECK(f.g.positions.row(expect) == before.positions.row(v));
    CHECK(f.g.radius[expect] == before.radius[v]);
    CHECK((std::isnan(f.g.sdf[expect]) == std::isnan(before.sdf[v])));
    ++expect;
  }
  CHECK(f.g.sdf[r.old_to_new[f.limb_a]] == 0.25);
  // Samples of removed nodes moved to the junction they hung from.
  check_sample_partition(f.g, n0);
  const auto& s14 = f.g.samples[r.old_to_new[14]];
  CHECK(s14.size() == 4);
  CHECK(std::binary_search(s14.begin(), s14.end(), f.spur03));
  // The edge list maps through old_to_new.
  for (const auto& e : f.g.edges) CHECK(e[0] < e[1]);
}

TEST_CASE("pruning iterates when a removal merges branches", "[skeleton]") {
  // Junction J = node 10 on a long spine, a side node S three steps away carrying two short
  // spurs (0.2 and 0.3): removing the shorter makes S a degree-2 node, and the other spur then
  // becomes a terminal branch of length 0.3 + 0.6 from J.
  auto build = [] {
    SkeletonGraph g = make_graph({Vec3::Zero()}, {});
    add_chain(g, 0, Vec3(1, 0, 0), 1.0, 20);
    const int s = add_chain(g, 10, Vec3(0, 1, 0), 0.2, 3);  // S at 0.6 from J
    add_chain(g, s, Vec3(1, 1, 0), 0.1, 2);                 // spur 0.2
    add_chain(g, s, Vec3(-1, 1, 0), 0.1, 3);                // spur 0.3
    identity_samples(g);
    return g;
  };
  const double diag = bounding_box_diagonal(build().positions);

  SECTION("threshold between 0.3 and 0.9: only the first spur goes") {
    SkeletonGraph g = build();
    PruneOptions o;
    o.min_branch_length = 0.5 / diag;
    const PruneResult r = prune_short_branches(g, o);
    CHECK(r.removed_branches.size() == 1);
    CHECK(key_graph(g).end_nodes.size() == 3);
  }
  SECTION("threshold above 0.9: the merged branch goes too") {
    SkeletonGraph g = build();
    const int n0 = g.num_nodes();
    PruneOptions o;
    o.min_branch_length = 1.0 / diag;
    const PruneResult r = prune_short_branches(g, o);
    REQUIRE(r.removed_branches.size() == 2);
    CHECK(r.removed_branches[1].length == Approx(0.9));
    CHECK(r.removed_branches[1].to == 10);
    const KeyGraph k = key_graph(g);
    CHECK(k.end_nodes.size() == 2);
    CHECK(k.junctions.empty());
    CHECK(g.num_nodes() == 21);
    check_sample_partition(g, n0);
    CHECK(g.samples[10].size() == static_cast<std::size_t>(1 + n0 - 21));
  }
}

TEST_CASE("pruning never drops below two end nodes and breaks ties by end-node id", "[skeleton]") {
  SkeletonGraph g = make_graph({Vec3::Zero()}, {});
  const int a = add_chain(g, 0, Vec3(1, 0, 0), 0.1, 1);
  const int b = add_chain(g, 0, Vec3(0, 1, 0), 0.1, 1);
  const int c = add_chain(g, 0, Vec3(0, 0, 1), 0.1, 1);
  PruneOptions o;
  o.min_branch_length = 1.0;
  const PruneResult r = prune_short_branches(g, o);
  REQUIRE(r.removed_branches.size() == 1);
  CHECK(r.removed_branches[0].from == a);  // all three equally long
  CHECK(r.end_nodes_after == 2);
  CHECK(key_graph(g).end_nodes.size() == 2);
  CHECK(r.old_to_new == std::vector<int>{0, -1, 1, 2});
  (void)b;
  (void)c;
}

TEST_CASE("pruning options", "[skeleton]") {
  SECTION("only_above_end_nodes keeps the paper's reading available") {
    Figure f = make_figure();
    const SkeletonGraph before = f.g;
    PruneOptions o;
    o.only_above_end_nodes = 50;
    const PruneResult r = prune_short_branches(f.g, o);
    CHECK_FALSE(r.applied);
    CHECK(r.removed_nodes.empty());
    CHECK(f.g.positions == before.positions);
    CHECK(f.g.edges == before.edges);
    o.only_above_end_nodes = 6;  // 7 end nodes > 6: prunes
    CHECK(prune_short_branches(f.g, o).applied);
  }
  SECTION("a zero threshold changes nothing; pruning is idempotent") {
    Figure f = make_figure();
    const SkeletonGraph before = f.g;
    PruneOptions o;
    o.min_branch_length = 0.0;
    CHECK(prune_short_branches(f.g, o).removed_nodes.empty());
    CHECK(f.g.edges == before.edges);
    prune_short_branches(f.g);
    const SkeletonGraph once = f.g;
    CHECK(prune_short_branches(f.g).removed_nodes.empty());
    CHECK(f.g.positions == once.positions);
  }
  SECTION("bad options") {
    Figure f = make_figure();
    PruneOptions o;
    o.min_branch_length = -1.0;
    CHECK_THROWS_AS(prune_short_branches(f.g, o), InvalidInput);
    o = {};
    o.min_end_nodes = 1;
    CHECK_THROWS_AS(prune_short_branches(f.g, o), InvalidInput);
  }
  SECTION("graphs without key nodes are left alone") {
    SkeletonGraph g = skelsym::test::single_node();
    CHECK(prune_short_branches(g).removed_nodes.empty());
    SkeletonGraph cyc = make_graph({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1}, {1, 2}, {0, 2}});
    CHECK(prune_short_branches(cyc).removed_nodes.empty());
  }
}

TEST_CASE("short inner branches contract to their midpoint", "[skeleton]") {
  // Two junctions 0.2 apart (nodes 0 and 1), each with two long limbs.
  SkeletonGraph g = make_graph({{0, 0, 0}, {0.2, 0, 0}}, {{0, 1}});
  add_chain(g, 0, Vec3(-1, 1, 0), 1.0, 5);
  add_chain(g, 0, Vec3(-1, -1, 0), 1.0, 5);
  add_chain(g, 1, Vec3(1, 1, 0), 1.0, 5);
  add_chain(g, 1, Vec3(1, -1, 0), 1.0, 5);
  identity_samples(g);
  g.radius = Eigen::VectorXd::Ones(g.num_nodes());
  g.radius[1] = 3.0;
  const int n0 = g.num_nodes();

  SECTION("off by default") {
    CHECK(contract_short_inner_branches(g).contracted_branches.empty());
    CHECK(g.num_nodes() == n0);
  }
  SECTION("contracted") {
    ContractOptions o;
    o.min_branch_length = 0.05;
    const ContractResult r = contract_short_inner_branches(g, o);
    REQUIRE(r.contracted_branches.size() == 1);
    CHECK(g.num_nodes() == n0 - 1);
    CHECK(r.old_to_new[0] == 0);
    CHECK(r.old_to_new[1] == 0);
    CHECK(r.old_to_new[2] == 1);
    CHECK(g.positions(0, 0) == Approx(0.1));
    CHECK(g.radius[0] == Approx(2.0));
    const KeyGraph k = key_graph(g);
    CHECK(k.junctions == std::vector<int>{0});
    CHECK(k.degree[0] == 4);
    CHECK(k.end_nodes.size() == 4);
    CHECK(is_connected(g));
    check_sample_partition(g, n0);
    CHECK(g.samples[0] == std::vector<int>{0, 1});
  }
}

namespace {

// A body (a chain of 10 unit steps along x) with a long limb (10 unit steps along y from node
// 5) that ends in a hand: two digits at the limb's end and a third one at a junction 0.05
// further along the limb (a hand whose fingers the skeletonizer split over two junctions).
// On the body's far end, a head: three short bumps of length `bump` at a junction of radius 1.
struct Hand {
  SkeletonGraph g;
  int wrist = -1, finger_junction = -1, head = -1, limb_root = -1;
  std::vector<int> fingers, bumps;
};

Hand make_hand(double digit = 1.0, double bump = 1.0) {
  Hand h;
  h.g = make_graph({Vec3::Zero()}, {});
  h.head = add_chain(h.g, 0, Vec3(1, 0, 0), 1.0, 10);  // 1..10; the head junction is node 10
  h.limb_root = 5;
  h.wrist = add_chain(h.g, 5, Vec3(0, 1, 0), 1.0, 10);
  h.finger_junction = add_chain(h.g, h.wrist, Vec3(0, 1, 0), 0.05, 1);
  h.fingers.push_back(add_chain(h.g, h.wrist, Vec3(1, 1, 0), digit / 4, 4));
  h.fingers.push_back(add_chain(h.g, h.finger_junction, Vec3(0, 1, 0), digit / 4, 4));
  h.fingers.push_back(add_chain(h.g, h.finger_junction, Vec3(-1, 1, 0), digit / 4, 4));
  h.bumps.push_back(add_chain(h.g, h.head, Vec3(1, 0, 0), bump / 2, 2));
  h.bumps.push_back(add_chain(h.g, h.head, Vec3(0, 0, 1), bump / 2, 2));
  h.bumps.push_back(add_chain(h.g, h.head, Vec3(0, 0, -1), bump / 2, 2));
  identity_samples(h.g);
  h.g.radius = Eigen::VectorXd::Constant(h.g.num_nodes(), 0.2);
  h.g.radius[h.head] = 1.0;
  return h;
}

int end_count(const SkeletonGraph& g) { return static_cast<int>(key_graph(g).end_nodes.size()); }

}  // namespace

TEST_CASE("end forks of digits or of bumps collapse to one end node", "[skeleton]") {
  SECTION("a hand of three short fingers on a long arm, split over two junctions, becomes an end") {
    Hand h = make_hand(1.0, 3.0);  // fingers 1 against an arm of 10; the head's spurs reach 3 radii
    const MatX3d samples = h.g.positions;
    const int n = h.g.num_nodes();
    REQUIRE(end_count(h.g) == 1 + 3 + 3);  // body start, fingers, head spurs
    const ForkResult r = collapse_end_forks(h.g, samples);
    REQUIRE(r.collapsed_junctions == std::vector<int>{h.wrist});
    CHECK(r.removed_branches.size() == 3);
    CHECK(end_count(h.g) == 1 + 1 + 3);
    check_sample_partition(h.g, n);
    // The wrist is an end node now, and holds the fingers' samples.
    const int wrist = r.old_to_new[h.wrist];
    REQUIRE(wrist >= 0);
    CHECK(key_graph(h.g).degree[wrist] == 1);
    for (const int f : h.fingers) {
      CHECK(r.old_to_new[f] == -1);
      CHECK(std::binary_search(h.g.samples[wrist].begin(), h.g.samples[wrist].end(), f));
    }
    CHECK(collapse_end_forks(h.g, samples).removed_nodes.empty());  // idempotent
  }
  SECTION("long digits and far-reaching spurs are kept (ears, a snout)") {
    Hand h = make_hand(2.5, 3.0);  // 2.5 / 10 > 0.2; spurs reach 3 head radii > 1.5
    const SkeletonGraph before = h.g;
    const ForkResult r = collapse_end_forks(h.g, h.g.positions);
    CHECK(r.collapsed_junctions.empty());
    CHECK(h.g.edges == before.edges);
  }
  SECTION("three spurs inside the head's ball collapse, the head junction ends the body") {
    Hand h = make_hand(2.5, 1.2);  // spurs reach 1.2 head radii; their stem (the body) is 5 long
    const int n = h.g.num_nodes();
    const ForkResult r = collapse_end_forks(h.g, h.g.positions);
    REQUIRE(r.collapsed_junctions == std::vector<int>{h.head});
    CHECK(end_count(h.g) == 1 + 3 + 1);
    check_sample_partition(h.g, n);
    ForkOptions off;
    off.max_reach_ratio = 0.0;
    Hand k = make_hand(2.5, 1.2);
    CHECK(collapse_end_forks(k.g, k.g.positions, off).collapsed_junctions.empty());
  }
  SECTION("never below min_end_nodes; a loop beyond the junction is not a fork") {
    SkeletonGraph g = make_graph({Vec3::Zero()}, {});
    const int j = add_chain(g, 0, Vec3(1, 0, 0), 1.0, 10);
    add_chain(g, j, Vec3(1, 1, 0), 0.25, 4);
    add_chain(g, j, Vec3(1, -1, 0), 0.25, 4);
    identity_samples(g);
    g.radius = Eigen::VectorXd::Constant(g.num_nodes(), 0.2);
    SkeletonGraph two = g;
    ForkOptions o;
    o.min_end_nodes = 3;
    CHECK(collapse_end_forks(two, two.positions, o).collapsed_junctions.empty());  // 3 ends → 2
    CHECK(collapse_end_forks(g, g.positions).collapsed_junctions.size() == 1);     // → 2 ends
    // A small loop at the end of the limb: the part beyond the junction is not a tree.
    SkeletonGraph loop = make_graph({{0, 0, 0}, {5, 0, 0}, {5.5, 0.5, 0}, {5.5, -0.5, 0}, {6, 0, 0}, {6.5, 0, 0}, {6, 1, 0}},
                                    {{0, 1}, {1, 2}, {1, 3}, {2, 4}, {3, 4}, {4, 5}, {2, 6}});
    identity_samples(loop);
    loop.radius = Eigen::VectorXd::Constant(loop.num_nodes(), 0.2);
    CHECK(collapse_end_forks(loop, loop.positions).collapsed_junctions.empty());
  }
  SECTION("bad input") {
    Hand h = make_hand();
    ForkOptions o;
    o.max_digit_ratio = -1.0;
    CHECK_THROWS_AS(collapse_end_forks(h.g, h.g.positions, o), InvalidInput);
    o = {};
    o.min_end_nodes = 1;
    CHECK_THROWS_AS(collapse_end_forks(h.g, h.g.positions, o), InvalidInput);
    const MatX3d too_few = h.g.positions.topRows(3);
    CHECK_THROWS_AS(collapse_end_forks(h.g, too_few), InvalidInput);
    h.g.radius.resize(0);
    CHECK_THROWS_AS(collapse_end_forks(h.g, h.g.positions), InvalidInput);
  }
}
