// Every class of bad input ends in the right exception, whose message starts with the path.

#include <catch2/catch.hpp>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "skelsym/core/exceptions.h"
#include "skelsym/io/mesh_io.h"
#include "support/data_paths.h"

using skelsym::InvalidInput;
using skelsym::IoError;
using skelsym::read_mesh;
using skelsym::SurfaceMesh;
using skelsym::test::scratch_dir;
using skelsym::test::shared_data;
using skelsym::test::write_file;

namespace {


std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Reads `path` expecting exception E; checks the message starts with the path and contains
// `fragment`.
template <typename E>
void expect_error(const std::string& path, const std::string& fragment = "") {
  INFO(path);
  try {
    read_mesh(path);
    FAIL("no exception");
  } catch (const E& e) {
    const std::string msg = e.what();
    INFO(msg);
    CHECK(msg.rfind(path + ": ", 0) == 0);
    if (!fragment.empty()) CHECK(msg.find(fragment) != std::string::npos);
  }
}

const char* const kTri = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";

}  // namespace

TEST_CASE("file-level problems are IoError", "[io]") {
  const std::string dir = scratch_dir("io_err_file");
  expect_error<IoError>(dir + "/missing.off", "no such file");
  {
    const std::string p = write_file(dir, "x.foo", kTri);
    try {
      read_mesh(p);
      FAIL("no exception");
    } catch (const IoError& e) {
      CHECK(std::string(e.what()) ==
            p + ": unknown mesh format '.foo' (expected .obj, .off, .ply, .stl, .mesh)");
    }
    CHECK_THROWS_AS(read_mesh(write_file(dir, "noext", kTri)), IoError);
  }
  CHECK(skelsym::mesh_format_from_path("A.OFF") == skelsym::MeshFormat::Off);
  CHECK(skelsym::mesh_format_from_path("dir.v2/b.Mesh") == skelsym::MeshFormat::Medit);
  std::filesystem::create_directories(dir + "/folder.obj");
  expect_error<IoError>(dir + "/folder.obj", "directory");
  for (const char* ext : {"obj", "off", "ply", "stl", "mesh"}) {
    expect_error<IoError>(write_file(dir, std::string("empty.") + ext, ""), "empty file");
  }
}

TEST_CASE("garbage is IoError in every format", "[io]") {
  const std::string dir = scratch_dir("io_err_garbage");
  std::string noise;
  std::uint32_t x = 12345;
  for (int i = 0; i < 1000; ++i) {
    x = x * 1664525u + 1013904223u;  // fixed LCG: the same bytes every run
    noise += static_cast<char>(x >> 24);
  }
  for (const char* ext : {"obj", "off", "ply", "stl", "mesh"}) {
    expect_error<IoError>(write_file(dir, std::string("noise.") + ext, noise));
    expect_error<IoError>(write_file(dir, std::string("text.") + ext,
                                     "hello world\nthis is not a mesh\n"));
  }
  expect_error<IoError>(write_file(dir, "bad_number.off", "OFF\n3 1 0\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n"),
                        "line 4");
  expect_error<IoError>(write_file(dir, "bad_header.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"
                                                          "property float x\nbogus\nend_header\n"),
                        "line 5");
  expect_error<IoError>(write_file(dir, "bad.stl", "solid s\nfacet normal 0 0 1\nouter loop\n"
                                                   "vertex 0 0 0\nvertex 1 0 0\nendloop\n"),
                        "line 6");
}

TEST_CASE("truncated files and count mismatches are IoError", "[io]") {
  const std::string dir = scratch_dir("io_err_truncated");
  // Long numbers, so the data passes the size plausibility check and the parser itself
  // meets the end of the file.
  const std::string v3 = "0.000000 0.000000 0.000000\n1.000000 0.000000 0.000000\n"
                         "0.000000 1.000000 0.000000\n";
  expect_error<IoError>(write_file(dir, "v.off", "OFF\n4 1 0\n" + v3), "3 of 4 vertices");
  expect_error<IoError>(write_file(dir, "f.off", "OFF\n3 2 0\n" + v3 + "3 0 1 2\n"),
                        "1 of 2 faces");
  expect_error<IoError>(write_file(dir, "short.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n"),
                        "truncated");
  expect_error<IoError>(write_file(dir, "cut.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1"),
                        "end of file");
  const std::string horse = file_bytes(shared_data("meshes/common3d/horse.ply"));
  expect_error<IoError>(write_file(dir, "half.ply", horse.substr(0, horse.size() / 2)));
  expect_error<IoError>(write_file(dir, "cut.ply", horse.substr(0, horse.size() - 3)),
                        "premature end of file");
  expect_error<IoError>(write_file(dir, "header_only.ply", horse.substr(0, horse.find("end_header"))),
                        "end_header");
  // A binary STL missing its last byte is neither valid binary nor ASCII.
  std::string stl(84 + 50, '\0');
  stl[80] = 1;
  expect_error<IoError>(write_file(dir, "cut.stl", stl.substr(0, stl.size() - 1)), "binary STL");
  expect_error<IoError>(write_file(dir, "cut.mesh", "MeshVersionFormatted 1\nDimension 3\n"
                                                    "Vertices\n3\n0.000000 0.000000 0.000000 0\n1.000000 0.000000 0.000000 0\n"),
                        "end of file");
  expect_error<IoError>(write_file(dir, "cut.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n"),
                        "face with 2 vertices");
}

TEST_CASE("a lying header is rejected at once, without a huge allocation", "[io]") {
  const std::string dir = scratch_dir("io_err_lying");
  const auto t0 = std::chrono::steady_clock::now();
  expect_error<IoError>(write_file(dir, "huge.ply",
                                   "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\n"
                                   "property float x\nproperty float y\nproperty float z\n"
                                   "end_header\n0123456789"),
                        "lying header");
  expect_error<IoError>(write_file(dir, "huge_ascii.ply",
                                   "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                   "property float y\nproperty float z\nelement face 2000000000\n"
                                   "property list uchar int vertex_indices\nend_header\n"
                                   "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"));
  // A face list length beyond the file.
  std::string b = "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
                  "property float y\nproperty float z\n"
                  "element face 1\nproperty list int int vertex_indices\nend_header\n";
  const std::int32_t n = 2000000000;
  b.append(reinterpret_cast<const char*>(&n), 4);
  expect_error<IoError>(write_file(dir, "list.ply", b), "premature end of file");
  expect_error<IoError>(write_file(dir, "huge.off", "OFF\n100000000 1 0\n0 0 0\n"), "claims");
  expect_error<IoError>(write_file(dir, "huge2.off", "OFF\n9999999999999 1 0\n0 0 0\n"));
  expect_error<IoError>(write_file(dir, "poly.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n"
                                                    "2000000000 0 1 2\n"),
                        "more than the file holds");
  expect_error<IoError>(write_file(dir, "huge.mesh", "MeshVersionFormatted 1\nDimension 3\n"
                                                     "Vertices\n200000000\n0 0 0 0\n"),
                        "more than the file holds");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(seconds < 1.0);
}

TEST_CASE("content-level problems are InvalidInput", "[io]") {
  const std::string dir = scratch_dir("io_err_content");
  SECTION("non-finite coordinates") {
    expect_error<InvalidInput>(write_file(dir, "nan.off", "OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n"),
                               "line 4");
    expect_error<InvalidInput>(write_file(dir, "inf.off", "OFF\n3 1 0\n0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n"),
                               "non-finite");
    expect_error<InvalidInput>(write_file(dir, "big.off", "OFF\n3 1 0\n0 0 0\n1 0 1e999\n0 1 0\n3 0 1 2\n"),
                               "non-finite");
    expect_error<InvalidInput>(write_file(dir, "nan.obj", "v 0 0 0\nv NaN 0 0\nv 0 1 0\nf 1 2 3\n"),
                               "line 2");
    expect_error<InvalidInput>(write_file(dir, "inf.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"
                                                          "property float x\nproperty float y\n"
                                                          "property float z\nelement face 1\n"
                                                          "property list uchar int vertex_indices\n"
                                                          "end_header\n0 0 0\n-inf 0 0\n0 1 0\n3 0 1 2\n"),
                               "vertex 1");
    std::string stl(80, ' ');
    const std::uint32_t one = 1;
    stl.append(reinterpret_cast<const char*>(&one), 4);
    const float tri[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, std::numeric_limits<float>::quiet_NaN(), 1, 0};
    stl.append(reinterpret_cast<const char*>(tri), sizeof tri);
    stl.append(2, '\0');
    expect_error<InvalidInput>(write_file(dir, "nan.stl", stl), "non-finite");
    expect_error<InvalidInput>(write_file(dir, "nan.mesh", "MeshVersionFormatted 1\nDimension 3\n"
                                                           "Vertices\n1\nnan 0 0 0\nEnd\n"),
                               "line 5");
  }
  SECTION("indices out of range") {
    expect_error<InvalidInput>(write_file(dir, "oor.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"),
                               "line 6: vertex index 3 out of range (0..2)");
    expect_error<InvalidInput>(write_file(dir, "neg.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n"),
                               "out of range");
    expect_error<InvalidInput>(write_file(dir, "oor.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"),
                               "line 4: vertex index 4 out of range (1..3)");
    expect_error<InvalidInput>(write_file(dir, "neg.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n"),
                               "line 4: relative vertex index -4 out of range");
    expect_error<InvalidInput>(write_file(dir, "zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"),
                               "start at 1");
    expect_error<InvalidInput>(write_file(dir, "oor.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"
                                                          "property float x\nproperty float y\n"
                                                          "property float z\nelement face 1\n"
                                                          "property list uchar uint vertex_indices\n"
                                                          "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"),
                               "out of range");
    expect_error<InvalidInput>(write_file(dir, "oor.mesh", "MeshVersionFormatted 1\nDimension 3\n"
                                                           "Vertices\n3\n0 0 0 0\n1 0 0 0\n0 1 0 0\n"
                                                           "Triangles\n1\n1 2 4 0\nEnd\n"),
                               "line 10");
  }
  SECTION("empty meshes") {
    expect_error<InvalidInput>(write_file(dir, "empty.off", "OFF\n0 0 0\n"), "no vertices");
    expect_error<InvalidInput>(write_file(dir, "nofaces.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n"),
                               "no faces");
    expect_error<InvalidInput>(write_file(dir, "comments.obj", "# nothing here\n\n"), "no vertices");
    expect_error<InvalidInput>(write_file(dir, "alldegenerate.obj", "v 0 0 0\nv 1 0 0\nf 1 2 2\n"),
                               "degenerate");
    expect_error<InvalidInput>(write_file(dir, "empty.stl", "solid x\nendsolid x\n"), "no vertices");
  }
}

TEST_CASE("validate_mesh and write_mesh reject inconsistent meshes", "[io]") {
  const std::string dir = scratch_dir("io_err_validate");
  SurfaceMesh m;
  m.V.resize(3, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  CHECK_NOTHROW(skelsym::validate_mesh(m, "m"));

  SurfaceMesh bad = m;
  bad.F(0, 2) = 3;
  CHECK_THROWS_WITH(skelsym::validate_mesh(bad, "m"), Catch::StartsWith("m: vertex index 3"));
  CHECK_THROWS_AS(skelsym::write_mesh(dir + "/bad.off", bad), InvalidInput);
  CHECK(!std::filesystem::exists(dir + "/bad.off"));

  bad = m;
  bad.V(1, 1) = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(skelsym::validate_mesh(bad, "m"), InvalidInput);
  bad = m;
  bad.VC.resize(2, 4);
  bad.VC.setOnes();
  CHECK_THROWS_AS(skelsym::validate_mesh(bad, "m"), InvalidInput);
  bad = m;
  bad.UV.resize(1, 2);
  bad.UV.setZero();
  CHECK_THROWS_AS(skelsym::validate_mesh(bad, "m"), InvalidInput);  // UV without FUV
  bad = m;
  bad.face_material = {2};
  bad.materials = {"a"};
  CHECK_THROWS_AS(skelsym::validate_mesh(bad, "m"), InvalidInput);
  CHECK_THROWS_AS(skelsym::validate_mesh(SurfaceMesh{}, "m"), InvalidInput);

  CHECK_THROWS_AS(skelsym::write_mesh(dir + "/out.mesh", m), IoError);
  CHECK_THROWS_AS(skelsym::write_mesh(dir + "/out.xyz", m), IoError);
  CHECK_THROWS_AS(skelsym::write_mesh(dir + "/no/such/dir/out.off", m), IoError);
}
