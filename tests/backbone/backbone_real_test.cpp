// Backbone detection on real meshes: the pairs are the ones a person would name, checked
// against tip labels written as rules on each model's own geometry (not against earlier output).
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "skelsym/backbone/backbone.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/skeleton/extract_skeleton.h"
#include "skelsym/skeleton/key_graph.h"
#include "support/data_paths.h"
#include "support/symmetry_eval.h"
#include "support/tip_labels.h"

using namespace skelsym;
using skelsym::test::shared_data;

namespace {

struct Label {
  std::string name;
  Vec3 tip;
};

Vec3 region(const SurfaceMesh& m, const std::function<double(const Vec3&)>& score) {
  return skelsym::test::extreme_region(m, score);
}

// A human standing along axis `up` with hands spread along `lateral`. The hands are the
// lateral extremes below `hand_height` (a fraction of the height; below the shoulders of a
// figure whose shoulder spikes stick out further than its hands, the libigl knight).
std::vector<Label> human_labels(const SurfaceMesh& m, int up, int lateral, double hand_height = 1.0) {
  const double c = 0.5 * (m.V.col(lateral).minCoeff() + m.V.col(lateral).maxCoeff());
  const double top = m.V.col(up).minCoeff() + hand_height * (m.V.col(up).maxCoeff() - m.V.col(up).minCoeff());
  return {{"head", region(m, [=](const Vec3& p) { return p(up); })},
          {"left hand", region(m, [=](const Vec3& p) { return p(up) <= top ? p(lateral) : -1e300; })},
          {"right hand", region(m, [=](const Vec3& p) { return p(up) <= top ? -p(lateral) : -1e300; })},
          {"left foot", region(m, [=](const Vec3& p) { return p(lateral) > c ? -p(up) : -1e300; })},
          {"right foot", region(m, [=](const Vec3& p) { return p(lateral) < c ? -p(up) : -1e300; })}};
}

// A quadruped standing along `up` (default z), body along `axis` (head towards +axis), legs
// spread along `lateral` (default x).
std::vector<Label> quadruped_labels(const SurfaceMesh& m, int axis, int up = 2, int lateral = 0) {
  const double cx = 0.5 * (m.V.col(lateral).minCoeff() + m.V.col(lateral).maxCoeff());
  const double ca = 0.5 * (m.V.col(axis).minCoeff() + m.V.col(axis).maxCoeff());
  auto foot = [&](bool left, bool front) {
    return region(m, [=](const Vec3& p) {
      return ((p(lateral) > cx) == left && (p(axis) > ca) == front) ? -p(up) : -1e300;
    });
  };
  return {{"head", region(m, [=](const Vec3& p) { return p(axis); })},
          {"tail", region(m, [=](const Vec3& p) { return -p(axis); })},
          {"left front foot", foot(true, true)},
          {"right front foot", foot(false, true)},
          {"left hind foot", foot(true, false)},
          {"right hind foot", foot(false, false)}};
}

// The label nearest to a skeleton node, if within `tolerance` × diagonal.
std::string label_of(const std::vector<Label>& labels, const Vec3& p, double tolerance) {
  std::string best = "?";
  double d = tolerance;
  for (const auto& l : labels)
    if ((l.tip - p).norm() < d) d = (l.tip - p).norm(), best = l.name;
  return best;
}

void check_pairs(const std::string& file, const std::vector<Label>& labels, double diagonal,
                 const std::set<std::set<std::string>>& expected,
                 const SkeletonExtractionOptions& so = {}) {
  INFO(file);
  const SurfaceMesh mesh = read_mesh(shared_data(file));
  const SkeletonExtractionResult sk = extract_skeleton(mesh, so);
  const BackboneResult r = detect_backbone(sk.skeleton, BackboneOptions::recommended());
  std::set<std::set<std::string>> found;
  for (const auto& p : r.pairs) {
    const std::string a = label_of(labels, r.skeleton.positions.row(p.a_node).transpose(), 0.1 * diagonal);
    const std::string b = label_of(labels, r.skeleton.positions.row(p.b_node).transpose(), 0.1 * diagonal);
    INFO("pair " << a << " + " << b << " (K_p " << p.affinity << ")");
    found.insert({a, b});
  }
  CHECK(found == expected);
}

}  // namespace

TEST_CASE("humans: hands with hands, feet with feet, the head on the backbone", "[backbone][real][slow]") {
  const std::set<std::set<std::string>> expected = {{"left hand", "right hand"}, {"left foot", "right foot"}};
  for (const auto& [file, up] : std::vector<std::pair<std::string, int>>{
           {"meshes/cgal/homer.off", 1}, {"meshes/tosca_5k/david0.off", 2},
           {"meshes/tosca_5k/victoria0.off", 2}, {"meshes/tosca_5k/michael0.off", 2}}) {
    const SurfaceMesh mesh = read_mesh(shared_data(file));
    check_pairs(file, human_labels(mesh, up, 0), bounding_box_diagonal(mesh.V), expected);
  }
  // The libigl knight (a coarse armoured figure, 2.5k vertices) with spikes on its shoulders.
  const SurfaceMesh knight = read_mesh(shared_data("meshes/libigl/decimated-knight.off"));
  check_pairs("meshes/libigl/decimated-knight.off", human_labels(knight, 1, 0, 0.6), bounding_box_diagonal(knight.V),
              expected);
}

// An upright figure along y with hands spread along x and ears on top of the head (the
// armadillos): the extreme points of each side.
std::vector<Label> armadillo_labels(const SurfaceMesh& m) {
  const double c = 0.5 * (m.V.col(0).minCoeff() + m.V.col(0).maxCoeff());
  auto side = [c](bool left, double v) { return (v > c) == left; };
  return {{"left hand", region(m, [](const Vec3& p) { return p(0); })},
          {"right hand", region(m, [](const Vec3& p) { return -p(0); })},
          {"left foot", region(m, [=](const Vec3& p) { return side(true, p(0)) ? -p(1) : -1e300; })},
          {"right foot", region(m, [=](const Vec3& p) { return side(false, p(0)) ? -p(1) : -1e300; })},
          {"left ear", region(m, [=](const Vec3& p) { return side(true, p(0)) ? p(1) : -1e300; })},
          {"right ear", region(m, [=](const Vec3& p) { return side(false, p(0)) ? p(1) : -1e300; })}};
}

TEST_CASE("armadillos: hands, feet and ears paired although one foot and the hands end in claws", "[backbone][real][slow]") {
  // The skeletons end one foot in a fork of toes and the other in one end node, and the hands
  // in two or three claws placed differently on the two sides; the claw and toe forks are
  // collapsed to the hand or foot (collapse_end_forks), so that the pairs are the ones a
  // person names. Before that: a toe paired with the tail, claws crossed (docs/backbone.md).
  const std::set<std::set<std::string>> expected = {
      {"left hand", "right hand"}, {"left foot", "right foot"}, {"left ear", "right ear"}};
  for (const std::string file : {"meshes/cgal/armadillo.off", "meshes/libigl/armadillo.obj"}) {
    const SurfaceMesh mesh = read_mesh(shared_data(file));
    check_pairs(file, armadillo_labels(mesh), bounding_box_diagonal(mesh.V), expected);
  }
}

TEST_CASE("armadillos on a proxy of the default size keep their pairs", "[backbone][real][slow]") {
  // Meshes above SkeletonExtractionOptions::proxy_above_faces are contracted on a decimated
  // proxy (a 100k-vertex mesh, 200k faces, could not go through skelsym-symmetrize in 10 s
  // otherwise). Forced here on the two armadillos (52k and 86k faces): with the default
  // 30k-face proxy both keep hands, feet and ears; a 20k-face proxy left each with two pairs
  // and a weak detection, and on the 208k-face subdivision paired a hand with a foot
  // (docs/benchmarks.md, "The proxy size and threshold").
  const std::set<std::set<std::string>> expected = {
      {"left hand", "right hand"}, {"left foot", "right foot"}, {"left ear", "right ear"}};
  SkeletonExtractionOptions so;
  so.proxy_above_faces = 1;  // always
  for (const std::string file : {"meshes/cgal/armadillo.off", "meshes/libigl/armadillo.obj"}) {
    const SurfaceMesh mesh = read_mesh(shared_data(file));
    REQUIRE(mesh.num_faces() > so.proxy.target_faces);
    check_pairs(file, armadillo_labels(mesh), bounding_box_diagonal(mesh.V), expected, so);
  }
}

// A plush toy standing (or sitting) along y with arms out along x: per side, the ear, the
// hand and the foot are the widest points within bands of the height, written down per model
// (fractions of the bounding box's height from the bottom).
struct Bands {
  double ear_from, hand_from, hand_to, foot_to;  ///< ear_from > 1: no ears
  int up = 1;                                    ///< the height axis; x is lateral
};

std::vector<Label> plush_labels(const SurfaceMesh& m, const Bands& b) {
  const int up = b.up;
  const double lo = m.V.col(up).minCoeff(), h = m.V.col(up).maxCoeff() - lo;
  auto widest = [&](bool left, double from, double to) {
    return region(m, [=](const Vec3& p) {
      const double t = (p(up) - lo) / h;
      return t >= from && t <= to ? (left ? p(0) : -p(0)) : -1e300;
    });
  };
  std::vector<Label> labels = {
      {"left hand", widest(true, b.hand_from, b.hand_to)}, {"right hand", widest(false, b.hand_from, b.hand_to)},
      {"left foot", widest(true, 0.0, b.foot_to)},        {"right foot", widest(false, 0.0, b.foot_to)}};
  if (b.ear_from <= 1.0) {
    labels.push_back({"left ear", widest(true, b.ear_from, 1.0)});
    labels.push_back({"right ear", widest(false, b.ear_from, 1.0)});
  }
  return labels;
}

TEST_CASE("plush toys: ears, hands and feet paired", "[backbone][real][slow]") {
  // Their plane labels fail by a little (docs/backbone.md: one or two pairs 5.7-6.4% of the
  // diagonal from the fitted plane's mirror, the skeleton placing the two end nodes of a pair
  // differently on their parts), so the parts are labelled by rules instead. The bear sits:
  // its feet stick out sideways above the bottom of its body (the outer parts of its feet
  // span 6-25% of its height, of its arms 48-65%). Cheburashka's round ears reach down to 64%
  // of its height, the outer parts of its hands span 22-45%.
  const std::set<std::set<std::string>> expected = {
      {"left ear", "right ear"}, {"left hand", "right hand"}, {"left foot", "right foot"}};
  for (const auto& [file, bands] : std::vector<std::pair<std::string, Bands>>{
           {"meshes/cgal/bear.off", {0.7, 0.3, 0.65, 0.3}},
           {"meshes/hsis_rigged/cheburashka.obj", {0.65, 0.25, 0.55, 0.2}},
           {"meshes/libigl/cheburashka.off", {0.65, 0.25, 0.55, 0.2}}}) {  // libigl's copy of the same model
    const SurfaceMesh mesh = read_mesh(shared_data(file));
    check_pairs(file, plush_labels(mesh, bands), bounding_box_diagonal(mesh.V), expected);
  }
}

TEST_CASE("CGAL man: hands with hands and feet with feet although the arms hang down", "[backbone][real][slow]") {
  // Standing along z with the arms hanging beside the hips, so that the widest point of the +x
  // side is a foot, not the hand (the rule of the other humans): the hands are the widest
  // points of each side between 35% and 55% of the height (they hang at 43-49%), the feet
  // those below 10%.
  const SurfaceMesh mesh = read_mesh(shared_data("meshes/cgal/man.off"));
  Bands b{2.0, 0.35, 0.55, 0.1};
  b.up = 2;
  check_pairs("meshes/cgal/man.off", plush_labels(mesh, b), bounding_box_diagonal(mesh.V),
              {{"left hand", "right hand"}, {"left foot", "right foot"}});
}

TEST_CASE("quadrupeds: front legs and hind legs paired, head and tail unpaired", "[backbone][real][slow]") {
  const std::set<std::set<std::string>> expected = {{"left front foot", "right front foot"},
                                                     {"left hind foot", "right hind foot"}};
  for (const auto& [file, axis] : std::vector<std::pair<std::string, int>>{
           {"meshes/tosca_5k/cat0.off", 1}, {"meshes/tosca_5k/dog0.off", 1}}) {
    const SurfaceMesh mesh = read_mesh(shared_data(file));
    check_pairs(file, quadruped_labels(mesh, axis), bounding_box_diagonal(mesh.V), expected);
  }
  // Posed, standing along y with the body along x and the legs spread along z (the libigl
  // horse's head is towards -x: front and hind swap names, the pairs do not).
  for (const std::string file : {"meshes/cgal/diplodocus.off", "meshes/libigl/horse_quad.obj"}) {
    const SurfaceMesh mesh = read_mesh(shared_data(file));
    check_pairs(file, quadruped_labels(mesh, 0, 1, 2), bounding_box_diagonal(mesh.V), expected);
  }
}

namespace {

// The two feet of one half of a posed quadruped (`front` along -axis when head_low): the lowest
// vertex of the half, and the lowest one farther than 15% of the diagonal from it; each
// labelled at the centroid of its own lowest band (extreme_region, kept to 8% of the diagonal
// around that vertex, so that two hooves at one height are not merged).
std::array<Vec3, 2> two_lowest(const SurfaceMesh& m, int axis, int up, bool low_half) {
  const double mid = 0.5 * (m.V.col(axis).minCoeff() + m.V.col(axis).maxCoeff());
  const double diagonal = bounding_box_diagonal(m.V);
  auto in_half = [=](const Vec3& p) { return (p(axis) < mid) == low_half; };
  auto lowest = [&](const std::function<bool(const Vec3&)>& allowed) {
    int best = -1;
    for (int i = 0; i < m.num_vertices(); ++i) {
      const Vec3 p = m.V.row(i).transpose();
      if (allowed(p) && (best < 0 || p(up) < m.V(best, up))) best = i;
    }
    const Vec3 at = m.V.row(best).transpose();
    return std::make_pair(at, region(m, [=](const Vec3& p) {
                            return allowed(p) && (p - at).norm() < 0.08 * diagonal ? -p(up) : -1e300;
                          }));
  };
  const auto first = lowest(in_half);
  const Vec3 first_at = first.first;
  const auto second = lowest([=](const Vec3& p) { return in_half(p) && (p - first_at).norm() > 0.15 * diagonal; });
  return {first.second, second.second};
}

}  // namespace

TEST_CASE("CGAL elk: its four ball feet paired across the body", "[backbone][real][slow]") {
  // A toy: a flat body with antlers, standing on four balls. Labels written down from the
  // model: the balls' centres (least-squares sphere fits to the model, radius 25-26). A-B and
  // C-D are the mirror pairs: A − B and C − D are parallel within 3° and their midpoints lie
  // on one plane normal to them (A − D and B − C are 81° apart). No axis-aligned plane fits
  // the model, so the plane test does not apply. Nothing else may be paired.
  const std::string file = "meshes/cgal/elk.off";
  const SurfaceMesh mesh = read_mesh(shared_data(file));
  const std::vector<Label> labels = {{"ball A", Vec3(25.6, -45.6, 28.4)},
                                     {"ball B", Vec3(-24.3, -49.5, -11.0)},
                                     {"ball C", Vec3(73.0, -54.1, -27.6)},
                                     {"ball D", Vec3(23.7, -56.3, -69.5)}};
  check_pairs(file, labels, bounding_box_diagonal(mesh.V), {{"ball A", "ball B"}, {"ball C", "ball D"}});
}

TEST_CASE("posed quadrupeds: the feet paired within the front and within the hind half", "[backbone][real][slow]") {
  // Labels from each model's own geometry (its up and body axes read off the model): the two
  // lowest parts of each half along the body are that half's feet. The models are posed (a
  // charging bull, an elephant raising its trunk, a standing horse), so no mirror plane fits
  // them; a foot must be paired with the other foot of its half, and every foot must be
  // paired. Other pairs (the bull's horns, the elephant's ears) are not labelled here.
  struct Case { std::string file; int axis, up; };
  for (const Case& c : std::vector<Case>{{"meshes/cgal/bull.off", 0, 1},
                                         {"meshes/cgal/elephant.off", 0, 1},
                                         {"meshes/common3d/horse.ply", 1, 2}}) {
    INFO(c.file);
    const SurfaceMesh mesh = read_mesh(shared_data(c.file));
    const double diagonal = bounding_box_diagonal(mesh.V);
    std::vector<Label> labels;
    for (const bool low : {true, false}) {
      const auto feet = two_lowest(mesh, c.axis, c.up, low);
      const std::string half = low ? "low-half foot " : "high-half foot ";
      labels.push_back({half + "A", feet[0]});
      labels.push_back({half + "B", feet[1]});
    }
    const BackboneResult r = detect_backbone(extract_skeleton(mesh).skeleton, BackboneOptions::recommended());
    std::set<std::set<std::string>> foot_pairs;
    for (const auto& p : r.pairs) {
      const std::string a = label_of(labels, r.skeleton.positions.row(p.a_node).transpose(), 0.1 * diagonal);
      const std::string b = label_of(labels, r.skeleton.positions.row(p.b_node).transpose(), 0.1 * diagonal);
      INFO("pair " << a << " + " << b << " (K_p " << p.affinity << ")");
      CHECK((a == "?") == (b == "?"));  // a foot pairs with a foot
      if (a != "?") foot_pairs.insert({a, b});
    }
    CHECK(foot_pairs == std::set<std::set<std::string>>{{"low-half foot A", "low-half foot B"},
                                                        {"high-half foot A", "high-half foot B"}});
  }
}

namespace {

// A pair (a, b) is right when the mirror of one tip lands within 5% of the diagonal of the
// other; the mirror of a point is the partner of its nearest ground-truth sample. Checks that
// every pair is right and that there are at least `min_pairs` (and at most `max_pairs`).
void check_against_truth(const SurfaceMesh& mesh, const std::vector<std::array<int, 2>>& truth, int min_pairs,
                         int max_pairs) {
  const double diagonal = bounding_box_diagonal(mesh.V);
  auto mirror = [&](const Vec3& p) {
    double best = std::numeric_limits<double>::infinity();
    int partner = -1;
    for (const auto& t : truth) {
      const double d = (mesh.V.row(t[0]).transpose() - p).norm();
      if (d < best) best = d, partner = t[1];
    }
    return Vec3(mesh.V.row(partner).transpose());
  };
  const BackboneResult r = detect_backbone(extract_skeleton(mesh).skeleton, BackboneOptions::recommended());
  CHECK(static_cast<int>(r.pairs.size()) >= min_pairs);
  CHECK(static_cast<int>(r.pairs.size()) <= max_pairs);
  for (const auto& p : r.pairs) {
    const Vec3 a = r.skeleton.positions.row(p.a_node).transpose();
    const Vec3 b = r.skeleton.positions.row(p.b_node).transpose();
    const double error = std::min((mirror(a) - b).norm(), (mirror(b) - a).norm()) / diagonal;
    INFO("pair at " << a.transpose() << " / " << b.transpose() << " (K_p " << p.affinity << ")");
    CHECK(error < 0.05);
  }
}

}  // namespace

TEST_CASE("TOSCA: every reported pair is a ground-truth mirror pair, limbs all paired", "[backbone][real][tosca][slow]") {
  // Labels from the data set rather than from rules: the ground-truth self-symmetry samples of
  // tosca_5k (SOURCES.md). Every model has at least its limb pairs (humans hands and feet,
  // quadrupeds front and hind legs, the centaur also arms); ears may be paired too when the
  // skeleton has both.
  const std::vector<std::pair<std::string, int>> shapes = {
      {"cat0", 2},      {"cat1", 2},      {"centaur0", 3},  {"david0", 2},      {"david1", 2},
      {"dog0", 2},      {"horse0", 2},    {"horse5", 2},    {"michael0", 2},    {"victoria0", 2},
      {"victoria1", 2}, {"wolf0", 2},     {"wolf1", 2},     {"8_gorilla_01", 2}, {"8_man_01", 2},
      {"8_woman_01", 2}};
  for (const auto& [name, min_pairs] : shapes) {
    INFO(name);
    const std::string base = shared_data("meshes/tosca_5k/" + name);
    const SurfaceMesh mesh = read_mesh(base + ".off");
    check_against_truth(mesh, skelsym::test::read_tosca_5k_pairs(base, mesh.num_vertices()), min_pairs, 4);
  }
}

TEST_CASE("KIDS: hands and feet paired against the dense ground truth, nothing on the head", "[backbone][real][slow]") {
  // The skeleton has three spurs on the dome of the head, two of which were paired (6.5% of the
  // diagonal off), and one hand ends in a fork of fingers; both forks are collapsed now
  // (collapse_end_forks). The file's map pairs every vertex (SOURCES.md); every 5th is used.
  const SurfaceMesh mesh = read_mesh(shared_data("meshes/kids/0001.isometry.1.off"));
  const std::vector<int> sym = skelsym::test::read_tosca_full_sym(shared_data("meshes/kids/sym.txt"), mesh.num_vertices());
  check_against_truth(mesh, skelsym::test::pairs_from_map(sym, 5), 2, 2);
}

TEST_CASE("TOSCA at full resolution: every pair a ground-truth mirror pair, limbs all paired", "[backbone][real][tosca][slow]") {
  // The original high-resolution meshes (28-53k vertices) with their dense maps (SOURCES.md;
  // every 10th vertex used): the skeleton is extracted from the full mesh, not from tosca_5k.
  struct Case { std::string mesh, sym; int min_pairs; };
  for (const Case& c : std::vector<Case>{{"cat0", "cat", 2}, {"cat1", "cat", 2}, {"michael1", "michael", 2}}) {
    INFO(c.mesh);
    const SurfaceMesh mesh = read_mesh(shared_data("meshes/tosca_full/" + c.mesh + ".off"));
    const std::vector<int> sym =
        skelsym::test::read_tosca_full_sym(shared_data("meshes/tosca_full/" + c.sym + ".sym"), mesh.num_vertices());
    check_against_truth(mesh, skelsym::test::pairs_from_map(sym, 10), c.min_pairs, 4);
  }
}

namespace {

// The model's own extrinsic mirror plane, for models built in a symmetric rest pose: the
// axis-aligned plane (near the bounding-box centre) that maps a vertex sample closest onto
// itself. Returns the axis, the plane's coordinate and the mean mirror error / diagonal.
struct MirrorPlane {
  int axis = 0;
  double at = 0.0, error = 0.0;
  [[nodiscard]] Vec3 reflect(Vec3 p) const {
    p(axis) = 2.0 * at - p(axis);
    return p;
  }
};

MirrorPlane fit_mirror_plane(const SurfaceMesh& m) {
  std::vector<Vec3> sample;
  const int step = std::max(1, m.num_vertices() / 1500);
  for (int i = 0; i < m.num_vertices(); i += step) sample.push_back(m.V.row(i).transpose());
  const Vec3 lo = m.V.colwise().minCoeff().transpose(), hi = m.V.colwise().maxCoeff().transpose();
  MirrorPlane best;
  best.error = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis)
    for (int t = -10; t <= 10; ++t) {
      MirrorPlane c;
      c.axis = axis;
      c.at = 0.5 * (lo(axis) + hi(axis)) + 0.005 * t * (hi(axis) - lo(axis));
      double sum = 0.0;
      for (const Vec3& p : sample) {
        const Vec3 q = c.reflect(p);
        double nearest = std::numeric_limits<double>::infinity();
        for (const Vec3& r : sample) nearest = std::min(nearest, (r - q).squaredNorm());
        sum += std::sqrt(nearest);
      }
      c.error = sum / static_cast<double>(sample.size()) / bounding_box_diagonal(m.V);
      if (c.error < best.error) best = c;
    }
  return best;
}

}  // namespace

TEST_CASE("animals in a symmetric rest pose: every pair mirrors across the model's plane", "[backbone][real][slow]") {
  // Labels from the models' own extrinsic symmetry (the plane is fitted and checked, below).
  // The armadillos are labelled by their extreme points instead (below). The HSIS cow is the
  // weak detection that the tie-break decides (BackboneOptions::tie_break_sigma_o): without
  // it the tail pairs with a hind foot and the udder with a spur on the rump; with it, horns,
  // ears, eyes and both pairs of feet (docs/backbone.md).
  for (const auto& [file, min_pairs] : std::vector<std::pair<std::string, int>>{
           {"meshes/cgal/camel.off", 2},       {"meshes/cgal/cow.off", 2},
           {"meshes/cgal/dino.off", 2},        {"meshes/cgal/triceratops.off", 2},
           {"meshes/common3d/spot.obj", 2},    {"meshes/hsis_rigged/wolf_clean.obj", 2},
           {"meshes/libigl/elephant.obj", 2},  {"meshes/libigl/camel_b.obj", 2},
           {"meshes/hsis_rigged/cow_clean.obj", 4}}) {
    INFO(file);
    const SurfaceMesh mesh = read_mesh(shared_data(file));
    const MirrorPlane plane = fit_mirror_plane(mesh);
    REQUIRE(plane.error < 0.015);  // the rest pose is symmetric, so the plane is a valid label
    const double diagonal = bounding_box_diagonal(mesh.V);
    SkeletonExtractionOptions so;
    so.repair.keep_largest_component = true;  // the HSIS wolf has 3 components; its body is one
    const BackboneResult r = detect_backbone(extract_skeleton(mesh, so).skeleton, BackboneOptions::recommended());
    CHECK(static_cast<int>(r.pairs.size()) >= min_pairs);
    for (const auto& p : r.pairs) {
      const Vec3 a = r.skeleton.positions.row(p.a_node).transpose();
      const Vec3 b = r.skeleton.positions.row(p.b_node).transpose();
      INFO("pair at " << a.transpose() << " / " << b.transpose() << " (K_p " << p.affinity << ")");
      CHECK((plane.reflect(a) - b).norm() / diagonal < 0.05);
    }
  }
}

TEST_CASE("libigl octopus: the arms pair as one reflection of their order around the body", "[backbone][real][slow]") {
  // Labels written down from the model: its eight arm tips (mesh vertices), in their order
  // around the body seen from above (the arms sweep out like a pinwheel; two curl up). No
  // plane fits the posed model, and with the arms joining the body at one place any of the
  // ring's reflections is an intrinsic symmetry: the backbone must run through two arms that
  // face each other (four apart in the ring) and every pair must be mirror images about them
  // in the ring. The skeleton says nothing about the order (all arms meet at one joint); the
  // mirror order at planar stars supplies it (AffinityOptions::star_min_branches).
  const std::string file = "meshes/libigl/octopus-low.mesh";
  const SurfaceMesh mesh = read_mesh(shared_data(file));
  const std::vector<Vec3> ring = {Vec3(0.529, -0.083, 0.085),  Vec3(0.186, -0.050, 0.163),
                                  Vec3(0.104, -0.296, 0.253),  Vec3(-0.245, -0.169, 0.355),
                                  Vec3(-0.461, 0.072, 0.054),  Vec3(-0.224, 0.141, -0.050),
                                  Vec3(-0.127, 0.408, -0.097), Vec3(0.125, 0.415, -0.106)};
  const double diagonal = bounding_box_diagonal(mesh.V);
  const BackboneResult r = detect_backbone(extract_skeleton(mesh).skeleton, BackboneOptions::recommended());
  // An end node's arm: the tip nearest to the surface it stands for (its samples).
  auto arm = [&](int node) {
    int best = -1;
    double d = 0.05 * diagonal;
    for (const int v : r.skeleton.samples[static_cast<std::size_t>(node)])
      for (std::size_t k = 0; k < ring.size(); ++k)
        if ((mesh.V.row(v).transpose() - ring[k]).norm() < d) d = (mesh.V.row(v).transpose() - ring[k]).norm(), best = static_cast<int>(k);
    return best;
  };
  const int p = arm(r.path.front()), q = arm(r.path.back());
  INFO("backbone from arm " << p << " to arm " << q);
  REQUIRE(p >= 0);
  REQUIRE(q >= 0);
  CHECK((p + 4) % 8 == q);
  CHECK(r.pairs.size() == 3);
  for (const auto& pair : r.pairs) {
    const int a = arm(pair.a_node), b = arm(pair.b_node);
    INFO("pair of arms " << a << " and " << b << " (K_p " << pair.affinity << ")");
    REQUIRE(a >= 0);
    REQUIRE(b >= 0);
    CHECK((a + b) % 8 == (2 * p) % 8);
  }
}

TEST_CASE("survey: pairs against the fitted mirror plane on every animal and human mesh (report)", "[.backbone-survey]") {
  // Prints, per model, the fitted plane's error and each pair's distance from the plane's
  // mirror (% of the diagonal). The plane is a valid label only where the rest pose is
  // symmetric (plane error below ~1.5%); docs/backbone.md lists the measured failures.
  std::vector<std::string> files = skelsym::test::animal_meshes();
  files.push_back("meshes/cgal/homer.off");
  for (const std::string& file : files) {
    const SurfaceMesh mesh = read_mesh(shared_data(file));
    const MirrorPlane plane = fit_mirror_plane(mesh);
    SkeletonExtractionOptions so;
    so.repair.keep_largest_component = true;
    const BackboneResult r = detect_backbone(extract_skeleton(mesh, so).skeleton, BackboneOptions::recommended());
    std::ostringstream line;
    line << file << ": plane error " << 100 * plane.error << "%, " << r.pairs.size() << " pairs at";
    for (const auto& p : r.pairs)
      line << ' ' << 100 * (plane.reflect(r.skeleton.positions.row(p.a_node).transpose()) -
                            r.skeleton.positions.row(p.b_node).transpose()).norm() / bounding_box_diagonal(mesh.V)
           << '%';
    WARN(line.str() << (r.confident ? "" : " (weak)"));
  }
}

TEST_CASE("the tie-break decides weak detections only", "[backbone][real]") {
  // BackboneOptions::tie_break_sigma_o re-ranks the candidates within weak_margin of the best.
  // A confident detection (the CGAL bear: margin 54%) must come out the same with it; the HSIS
  // cow (margin 0.2%) is decided by it and still reported as weak evidence.
  auto detect = [](const std::string& file, double sigma_o) {
    SkeletonExtractionOptions so;
    so.repair.keep_largest_component = true;
    BackboneOptions o = BackboneOptions::recommended();
    o.tie_break_sigma_o = sigma_o;
    return detect_backbone(extract_skeleton(read_mesh(shared_data(file)), so).skeleton, o);
  };
  const BackboneResult bear = detect("meshes/cgal/bear.off", 0.3), bear0 = detect("meshes/cgal/bear.off", 0.0);
  CHECK(bear.confident);
  CHECK_FALSE(bear.tie_broken);
  CHECK(bear.path == bear0.path);
  CHECK(bear.pairs.size() == bear0.pairs.size());
  const BackboneResult cow = detect("meshes/hsis_rigged/cow_clean.obj", 0.3);
  CHECK(cow.tie_broken);
  CHECK_FALSE(cow.confident);
  const BackboneResult cow0 = detect("meshes/hsis_rigged/cow_clean.obj", 0.0);
  CHECK_FALSE(cow0.tie_broken);
  CHECK(cow.path != cow0.path);  // the first ranking's winner runs P into a hind leg
}
