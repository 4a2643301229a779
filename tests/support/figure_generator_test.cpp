// The figure generator: watertight meshes for every seed and preset, determinism, the
// asymmetry it promises, and the property later tests rely on: the curve skeleton has one end
// node at each ground-truth end point.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <sstream>
#include <string>
#include <vector>

#include "skelsym/core/exceptions.h"
#include "skelsym/mesh/mesh_check.h"
#include "skelsym/skeleton/extract_skeleton.h"
#include "skelsym/skeleton/key_graph.h"
#include "support/figure_generator.h"

using namespace skelsym;
using namespace skelsym::test;

namespace {

struct NamedOptions {
  std::string name;
  FigureOptions options;
};

// Option sets covering every posture, pair count, asymmetry kind and limb removal.
std::vector<NamedOptions> option_sets(std::uint32_t seed) {
  std::vector<NamedOptions> sets;
  sets.push_back({"human", human_preset(seed)});
  sets.push_back({"quadruped", quadruped_preset(seed)});
  sets.push_back({"insect3", insect_preset(seed, 3)});
  sets.push_back({"insect4", insect_preset(seed, 4)});
  FigureOptions o = human_preset(seed);
  o.limb_pairs = 4;
  o.tail = true;
  o.posture = Posture::Upright;
  o.thickness_asymmetry = 0.2;
  o.random_asymmetry = true;
  o.joint_stagger = 0.05;
  sets.push_back({"upright4+tail, random asymmetry, stagger", o});
  o = quadruped_preset(seed);
  o.remove_limbs = {1};
  o.pose_angle_deg = 40.0;
  sets.push_back({"quadruped without right front leg, pose 40", o});
  return sets;
}

// End nodes of the skeleton matched greedily (closest pair first) to the expected end points;
// true when the counts agree and every point has its own end node within its tolerance.
bool skeleton_ends_match(const Figure& fig, const SkeletonGraph& g, std::string& why) {
  const KeyGraph kg = key_graph(g);
  std::ostringstream msg;
  if (kg.end_nodes.size() != fig.end_points.size()) {
    msg << kg.end_nodes.size() << " end nodes for " << fig.end_points.size() << " end points";
    why = msg.str();
    return false;
  }
  // Tolerance per end point: 1.5 × the radius there + 3% of the figure size.
  std::vector<double> tol;
  for (const Limb& l : fig.limbs) tol.push_back(1.5 * std::max(l.radius_base, l.radius_tip) + 0.03 * fig.size);
  while (tol.size() < fig.end_points.size()) tol.push_back(1.5 * fig.spine_radius.front() + 0.03 * fig.size);
  std::vector<char> used_node(kg.end_nodes.size(), 0), used_point(fig.end_points.size(), 0);
  for (std::size_t round = 0; round < fig.end_points.size(); ++round) {
    double best = 1e300;
    std::size_t bp = 0, bn = 0;
    for (std::size_t p = 0; p < fig.end_points.size(); ++p)
      for (std::size_t n = 0; n < kg.end_nodes.size(); ++n) {
        if (used_point[p] || used_node[n]) continue;
        const double d = (g.positions.row(kg.end_nodes[n]).transpose() - fig.end_points[p]).norm() / tol[p];
        if (d < best) best = d, bp = p, bn = n;
      }
    used_point[bp] = used_node[bn] = 1;
    if (best > 1.0) {
      msg << "end point " << bp << " at " << fig.end_points[bp].transpose() << ": nearest free end node at "
          << best << " × tolerance";
      why = msg.str();
      return false;
    }
  }
  return true;
}

}  // namespace

TEST_CASE("generated figures are closed, manifold, genus 0, one outward component", "[generator]") {
  for (std::uint32_t seed = 1; seed <= 40; ++seed)
    for (const NamedOptions& set : option_sets(seed)) {
      const Figure fig = make_figure(set.options);
      const MeshCheck c = check_mesh(fig.mesh);
      INFO(set.name << ", seed " << seed << ": " << c.summary());
      REQUIRE(c.closed);
      REQUIRE(c.manifold);
      REQUIRE(c.oriented);
      REQUIRE(c.components == 1);
      REQUIRE(c.genus == 0);  // no limb touches the body or another limb
      REQUIRE(c.degenerate_faces == 0);
      REQUIRE(c.ready_for_skeleton);
      REQUIRE(c.signed_volume > 0.0);
    }
}

namespace {

// How many vertices of `m` have no vertex at their mirror image across x = 0 (within `tol`).
int vertices_without_mirror(const SurfaceMesh& m, double tol) {
  const std::vector<int> mirror = mirror_vertices(m, tol);
  return static_cast<int>(std::count(mirror.begin(), mirror.end(), -1));
}

}  // namespace

TEST_CASE(
    "with a mirror-symmetric grid, an unposed symmetric figure is meshed as its own mirror image",
    "[generator]") {
  for (const bool quadruped : {false, true}) {
    FigureOptions o = quadruped ? quadruped_preset(2) : human_preset(2);
    o.length_asymmetry = o.thickness_asymmetry = 0.0;
    o.pose_angle_deg = 0.0;
    o.mirror_symmetric_grid = true;
    const Figure mirrored = make_figure(o);
    INFO((quadruped ? "quadruped" : "human")
         << ", " << mirrored.mesh.num_vertices() << " vertices");
    const MeshCheck c = check_mesh(mirrored.mesh);
    CHECK(c.closed);
    CHECK(c.manifold);
    CHECK(c.components == 1);
    CHECK(c.genus == 0);
    CHECK(c.degenerate_faces == 0);
    const double tol = 1e-9 * mirrored.size;
    CHECK(vertices_without_mirror(mirrored.mesh, tol) == 0);
    // The plain split is not its own mirror image: most crossing points have no partner.
    o.mirror_symmetric_grid = false;
    const Figure plain = make_figure(o);
    CHECK(vertices_without_mirror(plain.mesh, tol) > plain.mesh.num_vertices() / 4);
  }
}

TEST_CASE("a seed gives the same figure, another seed a different one", "[generator]") {
  for (const NamedOptions& set : option_sets(7)) {
    INFO(set.name);
    const Figure a = make_figure(set.options);
    const Figure b = make_figure(set.options);
    REQUIRE(a.mesh.V.rows() == b.mesh.V.rows());
    REQUIRE(a.mesh.F.rows() == b.mesh.F.rows());
    CHECK(a.mesh.V == b.mesh.V);
    CHECK(a.mesh.F == b.mesh.F);
    FigureOptions other = set.options;
    other.seed = 8;
    const Figure c = make_figure(other);
    CHECK((c.mesh.V.rows() != a.mesh.V.rows() || c.mesh.V != a.mesh.V));
    CHECK(c.limbs.front().tip != a.limbs.front().tip);
  }
}

TEST_CASE("ground truth: ids, pairs, mirror sides and length asymmetry", "[generator]") {
  for (std::uint32_t seed = 1; seed <= 40; ++seed) {
    const Figure fig = make_figure(quadruped_preset(seed));
    INFO("seed " << seed);
    REQUIRE(fig.limbs.size() == 6);
    REQUIRE(fig.pairs.size() == 2);
    CHECK(fig.end_points.size() == 6);  // head and tail cover both spine ends
    for (const auto& pr : fig.pairs) {
      const Limb* l = fig.limb(pr[0]);
      const Limb* r = fig.limb(pr[1]);
      REQUIRE(l);
      REQUIRE(r);
      CHECK(l->left);
      CHECK(!r->left);
      CHECK(l->pair == r->id);
      CHECK(r->pair == l->id);
      CHECK(l->tip.x() > 0.0);
      CHECK(r->tip.x() < 0.0);
      CHECK(r->length == Approx(1.2 * l->length).epsilon(1e-9));
      CHECK(r->radius_base == Approx(l->radius_base));
    }
    for (const Vec3& p : fig.spine) CHECK(p.x() == 0.0);  // the body lies in the mirror plane
  }
  FigureOptions o = human_preset(3);
  o.length_asymmetry = 0.0;
  o.thickness_asymmetry = 0.25;
  const Figure fig = make_figure(o);
  for (const auto& pr : fig.pairs) {
    CHECK(fig.limb(pr[1])->length == Approx(fig.limb(pr[0])->length));
    CHECK(fig.limb(pr[1])->radius_base == Approx(1.25 * fig.limb(pr[0])->radius_base));
  }
}

TEST_CASE("removing a limb leaves the others unchanged", "[generator]") {
  const Figure full = make_figure(human_preset(5));
  FigureOptions o = human_preset(5);
  o.remove_limbs = {3};  // right leg
  const Figure cut = make_figure(o);
  CHECK(cut.limbs.size() == full.limbs.size() - 1);
  CHECK(cut.limb(3) == nullptr);
  CHECK(cut.limb(2)->pair == -1);
  REQUIRE(cut.pairs.size() == 1);
  CHECK(cut.pairs[0] == std::array<int, 2>{0, 1});
  for (const Limb& l : cut.limbs) CHECK(l.joints == full.limb(l.id)->joints);
  CHECK(cut.end_points.size() == 4);  // the left leg still covers the hip end
  o.remove_limbs = {2, 3};
  CHECK(make_figure(o).end_points.size() == 4);  // no legs: the hip end is bare
  CHECK(check_mesh(cut.mesh).components == 1);
}

TEST_CASE("a claw on one limb adds one branch and leaves the limbs unchanged", "[generator]") {
  const Figure full = make_figure(human_preset(5));
  FigureOptions o = human_preset(5);
  o.claw_limbs = {0};  // left arm
  const Figure clawed = make_figure(o);
  REQUIRE(clawed.claw_tips.size() == 1);
  CHECK(clawed.end_points.size() == full.end_points.size() + 1);
  CHECK(clawed.limbs.size() == full.limbs.size());
  for (const Limb& l : clawed.limbs) CHECK(l.joints == full.limb(l.id)->joints);
  const auto& j = full.limb(0)->joints;
  const Vec3 root = 0.5 * (j[j.size() - 2] + j.back());
  CHECK(clawed.claw_tips[0].x() > root.x());  // away from the mirror plane (+x: the left side)
  const MeshCheck mc = check_mesh(clawed.mesh);
  CHECK(mc.components == 1);
  CHECK(mc.closed);
  CHECK(clawed.mesh.num_vertices() > full.mesh.num_vertices());
  o.claw_limbs = {7};  // no such limb
  CHECK_THROWS_AS(make_figure(o), InvalidInput);
}

TEST_CASE("invalid figure options are refused", "[generator]") {
  FigureOptions o;
  o.limb_pairs = 5;
  CHECK_THROWS_AS(make_figure(o), InvalidInput);
  o = FigureOptions{};
  o.remove_limbs = {5};  // no tail
  CHECK_THROWS_AS(make_figure(o), InvalidInput);
  o = FigureOptions{};
  o.voxel = 0.0;
  CHECK_THROWS_AS(make_figure(o), InvalidInput);
}

TEST_CASE("the skeleton has one end node at each limb tip", "[generator][skeleton][slow]") {
  for (const bool quadruped : {false, true}) {
    int ok = 0;
    std::string failures;
    for (std::uint32_t seed = 1; seed <= 40; ++seed) {
      const Figure fig = make_figure(quadruped ? quadruped_preset(seed) : human_preset(seed));
      const SkeletonExtractionResult r = extract_skeleton(fig.mesh);
      std::string why;
      if (skeleton_ends_match(fig, r.skeleton, why))
        ++ok;
      else
        failures += "\n  seed " + std::to_string(seed) + ": " + why;
    }
    const double rate = ok / 40.0;
    WARN((quadruped ? "quadruped" : "human") << ": skeleton end nodes at the tips for " << ok
                                             << "/40 seeds" << failures);
    CHECK(rate >= 0.95);
  }
}

// Sizes and times for docs/figure_generator.md (hidden: run with "[.generator-stats]").
TEST_CASE("figure sizes and generation times", "[.generator-stats]") {
  for (const std::string& name : {std::string("human"), std::string("quadruped"), std::string("insect3"),
                                  std::string("insect4")}) {
    double t_sum = 0, t_max = 0, v_min = 1e9, v_max = 0, v_sum = 0, f_sum = 0;
    int resamples = 0;
    for (std::uint32_t seed = 1; seed <= 40; ++seed) {
      const FigureOptions o = name == "human"       ? human_preset(seed)
                              : name == "quadruped" ? quadruped_preset(seed)
                              : name == "insect3"   ? insect_preset(seed, 3)
                                                    : insect_preset(seed, 4);
      const Figure fig = make_figure(o);
      t_sum += fig.seconds;
      t_max = std::max(t_max, fig.seconds);
      const double nv = fig.mesh.num_vertices();
      v_min = std::min(v_min, nv);
      v_max = std::max(v_max, nv);
      v_sum += nv;
      f_sum += fig.mesh.num_faces();
      resamples += fig.pose_resamples;
    }
    WARN(name << ": mean " << t_sum / 40 << " s, max " << t_max << " s; vertices " << v_min << ".." << v_max
              << " (mean " << v_sum / 40 << "), faces mean " << f_sum / 40 << "; pose resamples " << resamples
              << " in 40 figures");
  }
}
