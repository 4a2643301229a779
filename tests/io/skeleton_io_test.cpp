#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>

#include "skeleton/graph_builders.h"
#include "skelsym/core/exceptions.h"
#include "skelsym/io/skeleton_io.h"
#include "skelsym/skeleton/key_graph.h"
#include "support/data_paths.h"

using namespace skelsym;
using skelsym::test::add_chain;
using skelsym::test::make_graph;
using skelsym::test::scratch_dir;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <typename M>
bool same_bits(const M& A, const M& B) {
  if (A.rows() != B.rows() || A.cols() != B.cols()) return false;
  for (Eigen::Index i = 0; i < A.size(); ++i)
    if (!same_bits(A.data()[i], B.data()[i])) return false;
  return true;
}

void check_identical(const SkeletonGraph& a, const SkeletonGraph& b) {
  CHECK(a.dimension == b.dimension);
  CHECK(same_bits(a.positions, b.positions));
  CHECK(a.edges == b.edges);
  CHECK(a.samples == b.samples);
  CHECK(same_bits(a.radius, b.radius));
  CHECK(same_bits(a.sdf, b.sdf));
  CHECK(same_bits(a.normalization.offset, b.normalization.offset));
  CHECK(same_bits(a.normalization.scale, b.normalization.scale));
}

// A tree with awkward doubles, samples, radius and a partly-NaN sdf.
SkeletonGraph awkward_graph() {
  SkeletonGraph g = make_graph({{0.1, 1.0 / 3.0, -0.0}}, {});
  add_chain(g, 0, Vec3(1, 0.3, 0.7), std::sqrt(2.0), 4);
  add_chain(g, 0, Vec3(-1, 1e-300, 0), 0.7, 3);
  add_chain(g, 2, Vec3(0, 0, 1), 1e-7, 2);
  g.positions(3, 1) = 123456789.123456789;
  skelsym::test::identity_samples(g);
  g.samples[0] = {0, 100, 2000};
  g.radius = Eigen::VectorXd::LinSpaced(g.num_nodes(), 0.01, 1.0 / 7.0);
  g.sdf = Eigen::VectorXd::Constant(g.num_nodes(), std::numeric_limits<double>::quiet_NaN());
  g.sdf[4] = 0.123456789012345678;
  g.sdf[7] = 5e-324;  // a denormal
  g.normalization.offset = Vec3(-0.1, 2.0 / 3.0, 1e10);
  g.normalization.scale = 1.0 / 3.0;
  return g;
}

// A minimal valid document, as a user might write by hand (derived fields left out).
const char* kMinimal = R"({"format": "skelsym-skeleton", "version": 1, "dimension": 3,
 "units": "input", "normalization": {"offset": [0, 0, 0], "scale": 1},
 "has_samples": true, "has_radius": false, "has_sdf": false,
 "nodes": [{"id": 0, "position": [0, 0, 0], "samples": [0, 1]},
           {"id": 1, "position": [1, 0, 0], "samples": [2]},
           {"id": 2, "position": [2, 0, 0], "samples": [3]}],
 "edges": [[0, 1], [1, 2]],
 "source": {"vertices": 4}})";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("skeleton files round-trip exactly and re-write byte-identically", "[skeleton_io]") {
  const std::string dir = scratch_dir("skeleton_io_roundtrip");
  const SkeletonGraph g = awkward_graph();
  SkeletonFileInfo info;
  info.source_path = "meshes/cgal/man.off";
  info.source_vertices = 2001;
  info.generator = "skelsym-skeleton 0.1.0";
  info.strings = {{"zeta", "last"}, {"alpha", "first"}};
  info.numbers = {{"mcf.w_H", 0.1}, {"prune.min_branch_length", 0.05}};

  const std::string obj = dir + "/s.obj", json = dir + "/s.json";
  write_skeleton(obj, json, g, info);
  const SkeletonFile f = read_skeleton_file(json);
  check_identical(g, f.skeleton);
  CHECK(f.info.source_path == info.source_path);
  CHECK(f.info.source_vertices == 2001);
  CHECK(f.info.generator == info.generator);
  CHECK(f.info.strings ==
        std::vector<std::pair<std::string, std::string>>{{"alpha", "first"}, {"zeta", "last"}});
  CHECK(f.info.numbers ==
        std::vector<std::pair<std::string, double>>{{"mcf.w_H", 0.1}, {"prune.min_branch_length", 0.05}});
  check_identical(g, read_skeleton_pair(obj, json));

  // Same graph → same bytes, also after a read.
  const std::string obj2 = dir + "/t.obj", json2 = dir + "/t.json";
  write_skeleton(obj2, json2, f.skeleton, f.info);
  CHECK(slurp(obj) == slurp(obj2));
  CHECK(slurp(json) == slurp(json2));

  // The derived fields are there for readers that do not recompute them.
  const std::string text = slurp(json);
  CHECK(text.find("\"end_nodes\"") != std::string::npos);
  CHECK(text.find("\"branches\"") != std::string::npos);
  CHECK(text.find("\"loops\": 0") != std::string::npos);
  // The OBJ opens as a polyline: v lines then l lines, 1-based.
  const std::string o = slurp(obj);
  CHECK(o.find("\nl 1 2\n") != std::string::npos);
}

TEST_CASE("optional per-node fields stay absent; 2D and loops round-trip", "[skeleton_io]") {
  const std::string dir = scratch_dir("skeleton_io_optional");
  SECTION("no samples, radius or sdf") {
    SkeletonGraph g = make_graph({{0, 0, 0}, {1, 2, 3}, {4, 5, 6}}, {{0, 1}, {1, 2}});
    write_skeleton(dir + "/a.obj", dir + "/a.json", g);
    const SkeletonGraph r = read_skeleton_pair(dir + "/a.obj", dir + "/a.json");
    check_identical(g, r);
    CHECK(r.samples.empty());
    CHECK(r.radius.size() == 0);
    CHECK(r.sdf.size() == 0);
  }
  SECTION("planar skeleton with a loop and an isolated node") {
    SkeletonGraph g = make_graph({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {5, 5, 0}, {2, 0, 0}},
                                 {{0, 1}, {1, 2}, {2, 3}, {0, 3}, {1, 5}});
    g.dimension = 2;
    write_skeleton(dir + "/b.obj", dir + "/b.json", g);
    const SkeletonGraph r = read_skeleton(dir + "/b.json");
    check_identical(g, r);
    CHECK(slurp(dir + "/b.json").find("\"loops\": 1") != std::string::npos);
  }
  SECTION("empty samples lists are kept when samples are present") {
    SkeletonGraph g = make_graph({{0, 0, 0}, {1, 0, 0}}, {{0, 1}});
    g.samples = {{}, {0, 1}};
    write_skeleton_json(dir + "/c.json", g);
    CHECK(read_skeleton(dir + "/c.json").samples == g.samples);
  }
}

TEST_CASE("a rig skeleton survives TGF → JSON/OBJ → read", "[skeleton_io]") {
  const std::string dir = scratch_dir("skeleton_io_tgf");
  const SkeletonGraph g = read_tgf(skelsym::test::shared_data("meshes/libigl/hand.tgf"));
  write_skeleton(dir + "/hand.obj", dir + "/hand.json", g);
  const SkeletonGraph r = read_skeleton_pair(dir + "/hand.obj", dir + "/hand.json");
  check_identical(g, r);
  CHECK(key_graph(r).end_nodes.size() == 6);
}

TEST_CASE("a hand-written minimal document reads", "[skeleton_io]") {
  const std::string dir = scratch_dir("skeleton_io_minimal");
  spit(dir + "/m.json", kMinimal);
  const SkeletonFile f = read_skeleton_file(dir + "/m.json");
  CHECK(f.skeleton.num_nodes() == 3);
  CHECK(f.skeleton.samples[0] == std::vector<int>{0, 1});
  CHECK(f.info.source_vertices == 4);
}

TEST_CASE("malformed skeleton files throw the right error", "[skeleton_io]") {
  const std::string dir = scratch_dir("skeleton_io_malformed");
  const std::string path = dir + "/bad.json";
  auto read_text = [&](const std::string& text) {
    spit(path, text);
    return read_skeleton(path);
  };
  const std::string m = kMinimal;

  SECTION("file problems are IoError naming the path") {
    try {
      read_skeleton(dir + "/missing.json");
      FAIL("no throw");
    } catch (const IoError& e) {
      CHECK(std::string(e.what()).find("missing.json") != std::string::npos);
    }
    CHECK_THROWS_AS(read_text("{\"format\": \"skelsym-skeleton\", "), IoError);  // truncated
    CHECK_THROWS_AS(read_text("not json at all"), IoError);
    CHECK_THROWS_AS(read_text("[1, 2, 3]"), IoError);
    CHECK_THROWS_AS(read_text(replaced(m, "skelsym-skeleton", "other-format")), IoError);
    CHECK_THROWS_AS(read_text(replaced(m, "\"version\": 1", "\"version\": 2")), IoError);
    CHECK_THROWS_AS(read_text(replaced(m, "\"edges\"", "\"edgez\"")), IoError);
    CHECK_THROWS_AS(read_text(replaced(m, "[1, 0, 0]", "[1, 0]")), IoError);
    CHECK_THROWS_AS(read_text(replaced(m, "[1, 0, 0]", "[\"1\", 0, 0]")), IoError);
    CHECK_THROWS_AS(read_text(replaced(m, "[[0, 1], [1, 2]]", "[[0, 1, 2]]")), IoError);
    CHECK_THROWS_AS(read_text(replaced(m, "\"samples\": [2]", "\"samples\": 2")), IoError);
    CHECK_THROWS_AS(read_text(replaced(m, "\"units\": \"input\"", "\"units\": \"mm\"")), IoError);
  }
  SECTION("content problems are InvalidInput") {
    CHECK_THROWS_AS(read_text(replaced(m, "\"id\": 1", "\"id\": 5")), InvalidInput);
    CHECK_THROWS_AS(read_text(replaced(m, "\"id\": 1", "\"id\": -1")), InvalidInput);
    CHECK_THROWS_AS(read_text(replaced(m, "[1, 0, 0]", "[1, null, 0]")), InvalidInput);  // NaN
    CHECK_THROWS_AS(read_text(replaced(m, "[1, 2]]", "[1, 3]]")), InvalidInput);
    CHECK_THROWS_AS(read_text(replaced(m, "[1, 2]]", "[1, 0]]")), InvalidInput);  // duplicate
    CHECK_THROWS_AS(read_text(replaced(m, "[1, 2]]", "[1, 2], [2, 2]]")), InvalidInput);
    CHECK_THROWS_AS(read_text(replaced(m, "\"samples\": [2]", "\"samples\": [1]")), InvalidInput);
    CHECK_THROWS_AS(read_text(replaced(m, "[0, 1]}", "[1, 0]}")), InvalidInput);  // unsorted
    CHECK_THROWS_AS(read_text(replaced(m, "\"samples\": [3]", "\"samples\": [9]")), InvalidInput);
    CHECK_THROWS_AS(read_text(replaced(m, "\"dimension\": 3", "\"dimension\": 4")), InvalidInput);
    CHECK_THROWS_AS(read_text(replaced(m, "\"scale\": 1", "\"scale\": 0")), InvalidInput);
    CHECK_THROWS_AS(read_text(replaced(m, "\"source\"", "\"end_nodes\": [0, 1], \"source\"")),
                    InvalidInput);
    CHECK_THROWS_AS(read_text(replaced(m, "\"source\"", "\"loops\": 1, \"source\"")), InvalidInput);
    CHECK_NOTHROW(read_text(replaced(m, "\"source\"", "\"end_nodes\": [0, 2], \"loops\": 0, \"source\"")));
  }
  SECTION("an OBJ that disagrees with its JSON") {
    const SkeletonGraph g = awkward_graph();
    const std::string obj = dir + "/p.obj", json = dir + "/p.json";
    write_skeleton(obj, json, g);
    const std::string good = slurp(obj);
    spit(obj, replaced(good, "\nl 1 2\n", "\nl 2 3\n"));
    CHECK_THROWS_AS(read_skeleton_pair(obj, json), InvalidInput);
    spit(obj, replaced(good, "\nv ", "\nv 9 9 9\nv "));
    CHECK_THROWS_AS(read_skeleton_pair(obj, json), InvalidInput);
    spit(obj, good + "f 1 2 3\n");
    CHECK_THROWS_AS(read_skeleton_pair(obj, json), IoError);
    spit(obj, good + "l 1 99\n");
    CHECK_THROWS_AS(read_skeleton_pair(obj, json), IoError);
    CHECK_THROWS_AS(read_skeleton_pair(dir + "/none.obj", json), IoError);
    spit(obj, good);
    CHECK_NOTHROW(read_skeleton_pair(obj, json));
  }
}

TEST_CASE("writing refuses malformed graphs and metadata without touching the target",
          "[skeleton_io]") {
  const std::string dir = scratch_dir("skeleton_io_write_checks");
  SkeletonGraph g = make_graph({{0, 0, 0}, {1, 0, 0}}, {{0, 1}});
  SECTION("NaN position") {
    g.positions(1, 0) = std::nan("");
    CHECK_THROWS_AS(write_skeleton(dir + "/x.obj", dir + "/x.json", g), InvalidInput);
    CHECK_FALSE(std::filesystem::exists(dir + "/x.json"));
    CHECK_FALSE(std::filesystem::exists(dir + "/x.obj"));
  }
  SECTION("reserved metadata key") {
    SkeletonFileInfo info;
    info.strings = {{"path", "x"}};
    CHECK_THROWS_AS(write_skeleton_json(dir + "/x.json", g, info), InvalidInput);
  }
  SECTION("sample beyond the source's vertex count") {
    g.samples = {{0}, {7}};
    SkeletonFileInfo info;
    info.source_vertices = 5;
    CHECK_THROWS_AS(write_skeleton_json(dir + "/x.json", g, info), InvalidInput);
  }
  SECTION("unwritable folder") {
    CHECK_THROWS_AS(write_skeleton_json(dir + "/no/such/dir/x.json", g), IoError);
  }
}
