// Properties of the affinities, the score and the searches on stick skeletons built in code.
#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <set>

#include "skelsym/backbone/backbone.h"
#include "skelsym/core/exceptions.h"
#include "skelsym/skeleton/key_graph.h"
#include "skelsym/skeleton/skeleton_paths.h"
#include "skeleton/graph_builders.h"

using namespace skelsym;
using skelsym::test::add_chain;
using skelsym::test::make_graph;

namespace {

// A stick human in the unit cube: spine along y, head up, arms from the shoulder junction, legs
// from the hip junction. `arm_r` scales the right arm's length.
struct Stick {
  SkeletonGraph g;
  int head, hand_l, hand_r, foot_l, foot_r;
};

Stick stick_human(double arm_r = 1.0, double leg_r = 1.0) {
  Stick s;
  s.g = make_graph({Vec3(0.5, 0.3, 0.5)}, {});  // hip
  const int hip = 0;
  const int shoulder = add_chain(s.g, hip, Vec3(0, 1, 0), 0.02, 20);  // y = 0.7
  s.head = add_chain(s.g, shoulder, Vec3(0, 1, 0), 0.02, 8);
  s.hand_l = add_chain(s.g, shoulder, Vec3(-1, -0.2, 0), 0.02, 15);
  s.hand_r = add_chain(s.g, shoulder, Vec3(1, -0.2, 0), 0.02 * arm_r, 15);
  s.foot_l = add_chain(s.g, hip, Vec3(-0.3, -1, 0), 0.02, 12);
  s.foot_r = add_chain(s.g, hip, Vec3(0.3, -1, 0), 0.02 * leg_r, 12);
  s.g.normalization.scale = 1.0;  // already in unit-cube units
  return s;
}

int index_of(const EndNodeContext& ctx, int node) { return ctx.index_of_node[static_cast<std::size_t>(node)]; }

}  // namespace

TEST_CASE("node affinity follows the paper's cases", "[backbone][affinity]") {
  const Stick s = stick_human();
  const AffinityOptions opt;
  const EndNodeContext ctx = make_end_node_context(s.g, opt);
  REQUIRE(ctx.n() == 5);
  const auto path = shortest_path(s.g, s.head, s.foot_l);  // head → left foot
  const NodeAffinity a = node_affinity(ctx, path, opt);
  const int head = index_of(ctx, s.head), fl = index_of(ctx, s.foot_l), fr = index_of(ctx, s.foot_r);
  const int hl = index_of(ctx, s.hand_l), hr = index_of(ctx, s.hand_r);
  // A.2: end nodes on P match themselves with 1 and nothing else.
  CHECK(a.K(head, head) == 1.0);
  CHECK(a.K(fl, fl) == 1.0);
  CHECK(a.K(head, hl) == 0.0);
  // Off P: self-affinity 0.2; symmetric hands join P at the same point with equal lengths.
  CHECK(a.K(hl, hl) == Approx(0.2));
  CHECK(a.K(hl, hr) == Approx(1.0));
  CHECK(a.K(hl, hr) == a.K(hr, hl));
  // The right foot joins P at the hip, the hands at the shoulder: far apart, no affinity.
  CHECK(a.K(fr, hl) == 0.0);
}

TEST_CASE("A.1.a: end nodes of one hanging sub-tree do not match", "[backbone][affinity]") {
  // A spine with a forked limb: both tips hang from one sub-tree through a long stem.
  SkeletonGraph g = make_graph({Vec3(0.1, 0.5, 0.5)}, {});
  const int mid = add_chain(g, 0, Vec3(1, 0, 0), 0.02, 20);
  add_chain(g, mid, Vec3(1, 0, 0), 0.02, 20);
  const int stem = add_chain(g, mid, Vec3(0, 1, 0), 0.02, 10);
  const int t1 = add_chain(g, stem, Vec3(1, 1, 0), 0.02, 8);
  const int t2 = add_chain(g, stem, Vec3(-1, 1, 0), 0.02, 8);
  g.normalization.scale = 1.0;
  AffinityOptions opt;
  const EndNodeContext ctx = make_end_node_context(g, opt);
  const auto path = shortest_path(g, 0, 40);
  const NodeAffinity a = node_affinity(ctx, path, opt);
  CHECK(a.K(index_of(ctx, t1), index_of(ctx, t2)) == 0.0);
  // With the stem relaxation the pair is allowed once the stem is short enough.
  opt.max_stem = 0.25;
  const NodeAffinity b = node_affinity(ctx, path, opt);
  CHECK(b.K(index_of(ctx, t1), index_of(ctx, t2)) > 0.5);
}

TEST_CASE("the backbone of a symmetric stick human runs through the head", "[backbone]") {
  const Stick s = stick_human();
  for (const auto& options : {BackboneOptions::paper(), BackboneOptions::recommended()}) {
    const BackboneResult r = detect_backbone(s.g, options);
    REQUIRE(r.pairs.size() == 2);
    std::set<std::pair<int, int>> pairs;
    for (const auto& p : r.pairs) pairs.insert({p.a_node, p.b_node});
    CHECK(pairs.count({std::min(s.hand_l, s.hand_r), std::max(s.hand_l, s.hand_r)}) == 1);
    CHECK(pairs.count({std::min(s.foot_l, s.foot_r), std::max(s.foot_l, s.foot_r)}) == 1);
    CHECK(std::find(r.path.begin(), r.path.end(), s.head) != r.path.end());
    CHECK(r.confident);
  }
}

TEST_CASE("an asymmetric stick human still pairs its limbs", "[backbone]") {
  const Stick s = stick_human(1.25, 0.85);  // right arm 25% longer, right leg 15% shorter
  const BackboneResult r = detect_backbone(s.g, BackboneOptions::recommended());
  std::set<std::pair<int, int>> pairs;
  for (const auto& p : r.pairs) pairs.insert({p.a_node, p.b_node});
  CHECK(pairs == std::set<std::pair<int, int>>{{std::min(s.hand_l, s.hand_r), std::max(s.hand_l, s.hand_r)},
                                               {std::min(s.foot_l, s.foot_r), std::max(s.foot_l, s.foot_r)}});
}

TEST_CASE("too few end nodes and disconnected skeletons are refused", "[backbone]") {
  SkeletonGraph loop = make_graph({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)}, {{0, 1}, {1, 2}, {0, 2}});
  CHECK_THROWS_AS(detect_backbone(loop), InvalidInput);
  SkeletonGraph two = make_graph({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(3, 0, 0), Vec3(4, 0, 0)}, {{0, 1}, {2, 3}});
  CHECK_THROWS_AS(detect_backbone(two), InvalidInput);
}

TEST_CASE("the genetic search is deterministic and reaches the exhaustive optimum", "[backbone][genetic]") {
  // Random trees with many key nodes (where the GA is used): the GA's best equals exhaustive's.
  int agree = 0, total = 0;
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    std::mt19937 rng(seed);
    SkeletonGraph g = make_graph({Vec3(0.5, 0.5, 0.5)}, {});
    std::vector<int> junctions{0};
    for (int b = 0; b < 14; ++b) {
      const int from = junctions[rng() % junctions.size()];
      const Vec3 dir(static_cast<double>(rng() % 200) - 100.0, static_cast<double>(rng() % 200) - 100.0, 10.0);
      const int tip = add_chain(g, from, dir, 0.01, 3 + static_cast<int>(rng() % 10));
      if (rng() % 2) junctions.push_back(tip - static_cast<int>(rng() % 2));
    }
    g.normalization.scale = 1.0;
    if (key_graph(g).end_nodes.size() < 3) continue;
    BackboneOptions ga = BackboneOptions::recommended();
    ga.search = SearchMode::Genetic;
    ga.genetic.seed = seed;
    BackboneOptions ex = ga;
    ex.search = SearchMode::Exhaustive;
    const BackboneResult a = detect_backbone(g, ga), a2 = detect_backbone(g, ga), b = detect_backbone(g, ex);
    CHECK(a.path == a2.path);  // same seed, same result
    ++total;
    if (a.score >= b.score - 1e-12) ++agree;
    else WARN("seed " << seed << ": K " << b.key_nodes << " GA " << a.score << " (" << a.candidates_evaluated << " evals) vs exhaustive " << b.score << " (" << b.candidates_evaluated << ")");
  }
  INFO(agree << " of " << total);
  CHECK(agree >= 0.95 * total);
}

TEST_CASE("detection does not depend on the number of threads", "[backbone][genetic]") {
  // Candidates are scored in batches by worker threads; the search and its result must be the
  // same, bit for bit, whatever the thread count and timing.
  for (std::uint32_t seed : {3u, 8u}) {
    std::mt19937 rng(seed);
    SkeletonGraph g = make_graph({Vec3(0.5, 0.5, 0.5)}, {});
    std::vector<int> junctions{0};
    for (int b = 0; b < 16; ++b) {
      const int from = junctions[rng() % junctions.size()];
      const Vec3 dir(static_cast<double>(rng() % 200) - 100.0, static_cast<double>(rng() % 200) - 100.0, 10.0);
      const int tip = add_chain(g, from, dir, 0.01, 3 + static_cast<int>(rng() % 10));
      if (rng() % 2) junctions.push_back(tip - static_cast<int>(rng() % 2));
    }
    g.normalization.scale = 1.0;
    for (const SearchMode mode : {SearchMode::Genetic, SearchMode::Exhaustive}) {
      BackboneOptions o = BackboneOptions::recommended();
      o.search = mode;
      o.genetic.seed = seed;
      o.threads = 1;
      const BackboneResult one = detect_backbone(g, o);
      for (const int threads : {2, 3}) {
        o.threads = threads;
        const BackboneResult many = detect_backbone(g, o);
        INFO("seed " << seed << ", " << one.search << ", " << threads << " threads");
        CHECK(many.path == one.path);
        CHECK(many.score == one.score);  // exact equality: same arithmetic
        CHECK(many.J == one.J);
        CHECK(many.candidates_evaluated == one.candidates_evaluated);
        REQUIRE(many.pairs.size() == one.pairs.size());
        for (std::size_t k = 0; k < one.pairs.size(); ++k) {
          CHECK(many.pairs[k].a_node == one.pairs[k].a_node);
          CHECK(many.pairs[k].b_node == one.pairs[k].b_node);
          CHECK(many.pairs[k].affinity == one.pairs[k].affinity);
        }
        REQUIRE(many.top.size() == one.top.size());
        for (std::size_t k = 0; k < one.top.size(); ++k) {
          CHECK(many.top[k].path == one.top[k].path);
          CHECK(many.top[k].score == one.top[k].score);
        }
      }
    }
  }
}

namespace {

// Eight arms leaving one joint in a plane at uneven angles (an octopus seen from above), of
// lengths that repeat every third arm, so that equal lengths never face each other.
struct StarFigure {
  SkeletonGraph g;
  std::vector<int> tips;  // in cyclic order around the joint
};

StarFigure eight_arm_star(double tilt = 0.0) {
  StarFigure s;
  s.g = make_graph({Vec3(0.5, 0.5, 0.5)}, {});
  const double jitter[8] = {0, 9, -7, 4, -10, 6, -3, 8};  // degrees off an even 45° spacing
  const int steps[8] = {12, 14, 16, 12, 14, 16, 12, 14};
  for (int k = 0; k < 8; ++k) {
    const double a = (45.0 * k + jitter[k]) * M_PI / 180.0;
    // tilt > 0 spreads the arms out of the plane alternately (a sea urchin, not a disc).
    const Vec3 dir(std::cos(a), std::sin(a), k % 2 ? tilt : -tilt);
    s.tips.push_back(add_chain(s.g, 0, dir, 0.02, steps[k]));
  }
  s.g.normalization.scale = 1.0;
  return s;
}

// Position in the cyclic order of each tip the result names; P's ends p, q; checks that P's
// ends face each other and every pair mirrors about them: pos(a) + pos(b) ≡ 2 pos(p) (mod 8).
bool is_one_reflection(const StarFigure& s, const BackboneResult& r) {
  auto pos = [&](int node) {
    return static_cast<int>(std::find(s.tips.begin(), s.tips.end(), node) - s.tips.begin());
  };
  const int p = pos(r.path.front()), q = pos(r.path.back());
  if (p >= 8 || q >= 8 || (p + 4) % 8 != q) return false;
  for (const auto& pair : r.pairs)
    if ((pos(pair.a_node) + pos(pair.b_node)) % 8 != (2 * p) % 8) return false;
  return true;
}

}  // namespace

TEST_CASE("mirror order at a planar star: eight arms from one joint pair as one reflection", "[backbone][affinity]") {
  const StarFigure s = eight_arm_star();
  const EndNodeContext ctx = make_end_node_context(s.g, BackboneOptions::recommended().affinity);
  REQUIRE(ctx.stars.size() == 1);
  CHECK(ctx.stars[0].exits.size() == 8);
  // The skeleton alone cannot tell which arms face each other: every pairing has the same
  // geodesics, and the lengths favour arms that do not face each other.
  const BackboneResult paper = detect_backbone(s.g, BackboneOptions::paper());
  CHECK_FALSE(is_one_reflection(s, paper));
  const BackboneResult r = detect_backbone(s.g, BackboneOptions::recommended());
  CHECK(is_one_reflection(s, r));
  CHECK(r.pairs.size() == 3);
  // Out of the plane (arms spread alternately up and down by 40°) there is no cyclic order
  // to trust, and no star.
  const StarFigure urchin = eight_arm_star(0.85);
  CHECK(make_end_node_context(urchin.g, BackboneOptions::recommended().affinity).stars.empty());
}

TEST_CASE("mirror order at a star: arms seen edge-on may match each other", "[backbone][affinity]") {
  // A body joint with head, tail and two pairs of legs whose left and right members point the
  // same way in the plane of the star (the mirror is that plane): ties in the cyclic order.
  SkeletonGraph g = make_graph({Vec3(0.5, 0.5, 0.5)}, {});
  const int head = add_chain(g, 0, Vec3(1, 0, 0), 0.02, 15);
  const int tail = add_chain(g, 0, Vec3(-1, 0, 0), 0.02, 12);
  const int front_l = add_chain(g, 0, Vec3(0.5, -1, 0.1), 0.02, 14);
  const int front_r = add_chain(g, 0, Vec3(0.5, -1, -0.1), 0.02, 14);
  const int hind_l = add_chain(g, 0, Vec3(-0.5, -1, 0.1), 0.02, 14);
  const int hind_r = add_chain(g, 0, Vec3(-0.5, -1, -0.1), 0.02, 14);
  g.normalization.scale = 1.0;
  const AffinityOptions opt = BackboneOptions::recommended().affinity;
  const EndNodeContext ctx = make_end_node_context(g, opt);
  REQUIRE(ctx.stars.size() == 1);
  const auto path = shortest_path(g, head, tail);
  const NodeAffinity a = node_affinity(ctx, path, opt);
  auto K = [&](int u, int v) { return a.K(ctx.index_of_node[static_cast<std::size_t>(u)], ctx.index_of_node[static_cast<std::size_t>(v)]); };
  CHECK(K(front_l, front_r) > 0.5);
  CHECK(K(hind_l, hind_r) > 0.5);
  // Read as a strict order, all four legs lie on one side of P: no pair is allowed.
  AffinityOptions strict = opt;
  strict.star_tie_degrees = 0.0;
  const EndNodeContext strict_ctx = make_end_node_context(g, strict);
  const NodeAffinity b = node_affinity(strict_ctx, path, strict);
  CHECK(b.K(ctx.index_of_node[static_cast<std::size_t>(front_l)], ctx.index_of_node[static_cast<std::size_t>(front_r)]) == 0.0);
}
