// What each reader understands: real files (counts from SOURCES.md) and small hand-written
// files exercising one feature of a format each.

#include <catch2/catch.hpp>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>

#include <Eigen/Geometry>

#include "skelsym/core/exceptions.h"
#include "skelsym/io/mesh_io.h"
#include "support/data_paths.h"

using skelsym::MeshReadOptions;
using skelsym::MeshReadReport;
using skelsym::read_mesh;
using skelsym::SurfaceMesh;
using skelsym::test::scratch_dir;
using skelsym::test::shared_data;
using skelsym::test::write_file;

namespace {


bool has_warning(const MeshReadReport& r, const std::string& fragment) {
  for (const auto& w : r.warnings) {
    if (w.find(fragment) != std::string::npos) return true;
  }
  return false;
}

template <typename T>
void put(std::string& out, T v, bool big_endian) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian) std::reverse(b, b + sizeof(T));  // tests run on little-endian hosts
  out.append(reinterpret_cast<const char*>(b), sizeof(T));
}

double cpu_seconds() {
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

}  // namespace

TEST_CASE("real meshes read with the counts SOURCES.md lists", "[io]") {
  struct Expect { const char* file; int v, f; };
  const Expect cases[] = {
      {"meshes/cgal/armadillo.off", 26002, 52000},  {"meshes/cgal/bear.off", 13826, 27648},
      {"meshes/cgal/dino.off", 3916, 7828},         {"meshes/cgal/cactus.off", 620, 1236},
      {"meshes/common3d/horse.ply", 48485, 96966},  {"meshes/libigl/armadillo.obj", 43243, 86482},
      {"meshes/thingi/chair.obj", 5966, 12012},     {"meshes/hsis_rigged/wolf_clean.obj", 5075, 10018},
      {"meshes/libigl/octopus-low.mesh", 452, 898}, {"meshes/libigl/hand.mesh", 7234, 9556},
      {"meshes/kids/0001.isometry.1.off", 59727, 119344},
  };
  for (const Expect& e : cases) {
    INFO(e.file);
    MeshReadReport report;
    const SurfaceMesh m = read_mesh(shared_data(e.file), {}, &report);
    CHECK(m.num_vertices() == e.v);
    CHECK(m.num_faces() == e.f);
    CHECK(report.dropped_degenerate_faces == 0);
    CHECK(report.triangulated_polygons == 0);
    CHECK(m.face_source.empty());
  }
}

TEST_CASE("attributes of real files are recognised", "[io]") {
  const SurfaceMesh dino = read_mesh(shared_data("meshes/cgal/dino.off"));
  REQUIRE(dino.has_vertex_colors());
  CHECK(dino.VC(0, 0) == 192.0 / 255.0);  // "192 192 192 255" in the file
  CHECK(dino.VC(0, 3) == 1.0);

  const SurfaceMesh horse = read_mesh(shared_data("meshes/common3d/horse.ply"));
  CHECK(horse.has_normals());
  CHECK(horse.FN == horse.F);  // per-vertex normals use the vertex indices

  const SurfaceMesh spot = read_mesh(shared_data("meshes/common3d/spot.obj"));
  CHECK(spot.has_uv());
  CHECK(spot.UV.rows() == 3225);

  const SurfaceMesh chair = read_mesh(shared_data("meshes/thingi/chair.obj"));
  CHECK(chair.has_normals());
  CHECK(chair.material_library == "chair.mtl");
  CHECK(chair.materials == std::vector<std::string>{"None"});
  CHECK(chair.face_material.size() == 12012);
}

TEST_CASE("horse_quad.obj quads are triangulated with face_source", "[io]") {
  MeshReadReport report;
  const SurfaceMesh m = read_mesh(shared_data("meshes/libigl/horse_quad.obj"), {}, &report);
  CHECK(m.num_vertices() == 2400);
  CHECK(m.num_faces() == 4796);
  CHECK(report.triangulated_polygons == 2398);
  REQUIRE(m.face_source.size() == 4796);
  for (int f = 0; f < m.num_faces(); ++f) CHECK(m.face_source[static_cast<std::size_t>(f)] == f / 2);

  MeshReadOptions strict;
  strict.triangulate_polygons = false;
  CHECK_THROWS_AS(read_mesh(shared_data("meshes/libigl/horse_quad.obj"), strict),
                  skelsym::InvalidInput);
}

TEST_CASE("big meshes read fast", "[io]") {
  // The target is 0.2 s; the bound leaves room for a loaded CI machine. CPU time, not wall time.
  for (const char* f : {"meshes/common3d/horse.ply", "meshes/cgal/armadillo.off"}) {
    const double t0 = cpu_seconds();
    const SurfaceMesh m = read_mesh(shared_data(f));
    const double dt = cpu_seconds() - t0;
    INFO(f << " read in " << dt << " s");
    CHECK(m.num_faces() > 50000);
    CHECK(dt < 0.5);
  }
}

TEST_CASE("OBJ: corner forms, negative indices, CRLF, continuation, materials, colours", "[io]") {
  const std::string dir = scratch_dir("io_obj_features");
  const std::string path = write_file(dir, "quad.obj",
      "# a comment\r\n"
      "mtllib scene.mtl\r\n"
      "o square\r\n"
      "v 0 0 0 1 0 0\r\n"
      "v 1 0 0 0 1 0\r\n"
      "v 1 1 0 0 0 1\r\n"
      "v 0 1 0 1 1 1\r\n"
      "vt 0 0\r\nvt 1 0\r\nvt 1 1\r\nvt 0 1 0\r\n"
      "vn 0 0 1\r\n"
      "usemtl red\r\n"
      "f 1/1/1 2/2/1 3/3/1   # inline comment\r\n"
      "usemtl blue\r\n"
      "f -4/-4/-1 -2/-2/-1 \\\r\n"
      "  -1/-1/-1\r\n"
      "usemtl red\r\n"
      "f 1/1/1 3/3/1 4/4/1\r\n");
  MeshReadReport report;
  const SurfaceMesh m = read_mesh(path, {}, &report);
  REQUIRE(m.num_vertices() == 4);
  REQUIRE(m.num_faces() == 3);
  CHECK(m.F.row(0) == Eigen::RowVector3i(0, 1, 2));
  CHECK(m.F.row(1) == Eigen::RowVector3i(0, 2, 3));
  CHECK(m.FUV == m.F);
  CHECK((m.FN.array() == 0).all());
  CHECK(m.UV.rows() == 4);
  CHECK(m.UV(3, 1) == 1.0);
  REQUIRE(m.has_vertex_colors());
  CHECK(m.VC.row(1) == Eigen::RowVector4d(0, 1, 0, 1));
  CHECK(m.material_library == "scene.mtl");
  CHECK(m.materials == std::vector<std::string>{"red", "blue"});
  CHECK(m.face_material == std::vector<int>{0, 1, 0});
  CHECK(report.warnings.empty());
}

TEST_CASE("OBJ: v, v/vt and v//vn forms each", "[io]") {
  const std::string dir = scratch_dir("io_obj_forms");
  const std::string head = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n";
  const SurfaceMesh a = read_mesh(write_file(dir, "a.obj", head + "f 1 2 3\n"));
  CHECK(!a.has_uv());
  CHECK(!a.has_normals());
  const SurfaceMesh b = read_mesh(write_file(dir, "b.obj", head + "f 1/3 2/2 3/1\n"));
  CHECK(b.has_uv());
  CHECK(b.FUV.row(0) == Eigen::RowVector3i(2, 1, 0));
  CHECK(!b.has_normals());
  const SurfaceMesh c = read_mesh(write_file(dir, "c.obj", head + "f 1//1 2//1 3//1\n"));
  CHECK(c.has_normals());
  CHECK(!c.has_uv());
  // Positive indices may refer to vertices defined later in the file.
  const SurfaceMesh d = read_mesh(write_file(dir, "d.obj", "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"));
  CHECK(d.num_faces() == 1);
  // Mixing forms within one face is malformed.
  CHECK_THROWS_AS(read_mesh(write_file(dir, "e.obj", head + "f 1/1 2//1 3\n")), skelsym::IoError);
  // Faces that disagree on having UVs: geometry kept, UVs dropped with a warning.
  MeshReadReport report;
  const SurfaceMesh f = read_mesh(write_file(dir, "f.obj", head + "v 1 1 0\nf 1/1 2/2 3/3\nf 2 4 3\n"),
                                  {}, &report);
  CHECK(f.num_faces() == 2);
  CHECK(!f.has_uv());
  CHECK(has_warning(report, "UVs dropped"));
}

TEST_CASE("OBJ: non-convex polygon is ear-clipped, orientation kept", "[io]") {
  const std::string dir = scratch_dir("io_obj_polygon");
  // An L-shaped hexagon, counter-clockwise seen from +z; the fan from corner 0 would cover
  // the notch, ear clipping must not.
  const std::string path = write_file(dir, "l.obj",
      "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\n"
      "f 4 5 6 1 2 3\n");
  MeshReadReport report;
  const SurfaceMesh m = read_mesh(path, {}, &report);
  REQUIRE(m.num_faces() == 4);
  CHECK(report.triangulated_polygons == 1);
  CHECK(m.face_source == std::vector<int>{0, 0, 0, 0});
  double area = 0;
  for (int f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    const double z = (b - a).cross(c - a).z();
    CHECK(z > 0);  // no flipped or zero-area triangle
    area += 0.5 * z;
  }
  CHECK(area == Approx(3.0));
}

TEST_CASE("degenerate faces with a repeated index are dropped and counted", "[io]") {
  const std::string dir = scratch_dir("io_degenerate");
  MeshReadReport report;
  const SurfaceMesh m = read_mesh(write_file(dir, "d.off",
      "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n2 2 0\n"
      "3 0 1 2\n3 0 1 1\n4 0 1 2 0\n3 0 1 3\n"), {}, &report);
  CHECK(m.num_faces() == 2);
  CHECK(report.dropped_degenerate_faces == 2);  // the triangle and the quad repeating 0 / 1
  // Zero area with distinct indices is kept: repair decides what to do with it.
  const SurfaceMesh z = read_mesh(write_file(dir, "z.off",
      "OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n"));
  CHECK(z.num_faces() == 1);
}

TEST_CASE("OFF: comments, counts on the header line, edge count, face colours", "[io]") {
  const std::string dir = scratch_dir("io_off_features");
  const std::string path = write_file(dir, "c.off",
      "# comment before the header\n"
      "OFF 4 2 5   # counts on the header line, nonzero edges\n"
      "0 0 0\n"
      "1 0 0 # trailing comment\n"
      "\n"
      "1 1 0\n"
      "# comment between vertices\n"
      "0 1 0\n"
      "3 0 1 2 255 0 0\n"
      "3 0 2 3 0.0 0.5 1.0 0.25\n");
  const SurfaceMesh m = read_mesh(path);
  REQUIRE(m.num_vertices() == 4);
  REQUIRE(m.num_faces() == 2);
  CHECK(m.V.row(2) == Eigen::RowVector3d(1, 1, 0));
  REQUIRE(m.has_face_colors());
  CHECK(m.FC.row(0) == Eigen::RowVector4d(1, 0, 0, 1));
  CHECK(m.FC.row(1) == Eigen::RowVector4d(0, 0.5, 1, 0.25));
  CHECK(!m.has_vertex_colors());
}

TEST_CASE("OFF variants: COFF floats, NOFF, CNOFF, STOFF, 4OFF", "[io]") {
  const std::string dir = scratch_dir("io_off_variants");
  const SurfaceMesh c = read_mesh(write_file(dir, "c.off",
      "COFF\n3 1 0\n0 0 0 1.0 0 0\n1 0 0 0 1.0 0 0.5\n0 1 0 0 0 1.0 1\n3 0 1 2\n"));
  REQUIRE(c.has_vertex_colors());
  CHECK(c.VC.row(0) == Eigen::RowVector4d(1, 0, 0, 1));
  CHECK(c.VC.row(1) == Eigen::RowVector4d(0, 1, 0, 0.5));

  const SurfaceMesh n = read_mesh(write_file(dir, "n.off",
      "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 1 0\n3 0 1 2\n"));
  REQUIRE(n.has_normals());
  CHECK(n.N.row(2) == Eigen::RowVector3d(0, 1, 0));
  CHECK(n.FN == n.F);

  const SurfaceMesh cn = read_mesh(write_file(dir, "cn.off",
      "CNOFF\n3 1 0\n0 0 0 0 0 1 10 20 30 40\n1 0 0 0 0 1 0 0 0\n0 1 0 0 0 1 255 255 255\n"
      "3 0 1 2\n"));
  CHECK(cn.has_normals());
  REQUIRE(cn.has_vertex_colors());
  CHECK(cn.VC(0, 3) == 40.0 / 255.0);

  const SurfaceMesh st = read_mesh(write_file(dir, "st.off",
      "STOFF\n3 1 0\n0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n"));
  REQUIRE(st.has_uv());
  CHECK(st.UV.row(1) == Eigen::RowVector2d(1, 0));

  const SurfaceMesh h = read_mesh(write_file(dir, "h.off",
      "4OFF\n3 1 0\n0 0 0 1\n2 0 0 2\n0 3 0 3\n3 0 1 2\n"));
  CHECK(h.V.row(2) == Eigen::RowVector3d(0, 1, 0));
}

TEST_CASE("PLY ASCII: unknown elements and list properties are skipped", "[io]") {
  const std::string dir = scratch_dir("io_ply_ascii");
  const std::string path = write_file(dir, "a.ply",
      "ply\n"
      "format ascii 1.0\n"
      "comment made by hand\n"
      "element material 2\n"
      "property list uchar int ids\n"
      "property float shininess\n"
      "element vertex 4\n"
      "property float x\nproperty float y\nproperty double z\n"
      "property float quality\n"
      "property float red\nproperty float green\nproperty float blue\n"
      "property float u\nproperty float v\n"
      "element face 2\n"
      "property list uint8 int32 flags\n"
      "property list uchar uint vertex_index\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      "end_header\n"
      "3 1 2 3 0.5\n"
      "0 0.25\n"
      "0 0 0 9 1 0 0 0 0\n"
      "1 0 0 9 0 1 0 1 0\n"
      "1 1 0 9 0 0 1 1 1\n"
      "0 1 0 9 0.5 0.5 0.5 0 1\n"
      "2 7 7 3 0 1 2 255 0 0\n"
      "0 4 0 1 2 3 0 0 255\n");
  MeshReadReport report;
  const SurfaceMesh m = read_mesh(path, {}, &report);
  REQUIRE(m.num_vertices() == 4);
  REQUIRE(m.num_faces() == 3);  // the quad becomes two triangles
  CHECK(report.triangulated_polygons == 1);
  CHECK(m.face_source == std::vector<int>{0, 1, 1});
  CHECK(m.V.row(2) == Eigen::RowVector3d(1, 1, 0));
  REQUIRE(m.has_vertex_colors());
  CHECK(m.VC.row(3) == Eigen::RowVector4d(0.5, 0.5, 0.5, 1));
  REQUIRE(m.has_uv());
  CHECK(m.UV.row(2) == Eigen::RowVector2d(1, 1));
  REQUIRE(m.has_face_colors());
  CHECK(m.FC.row(0) == Eigen::RowVector4d(1, 0, 0, 1));
  CHECK(m.FC.row(2) == Eigen::RowVector4d(0, 0, 1, 1));
  CHECK(has_warning(report, "material"));
  CHECK(has_warning(report, "vertex.quality"));
}

TEST_CASE("PLY binary big endian with int counts and uint indices", "[io]") {
  const std::string dir = scratch_dir("io_ply_be");
  std::string b =
      "ply\r\n"  // CRLF header lines are accepted too
      "format binary_big_endian 1.0\n"
      "element vertex 3\n"
      "property double x\nproperty double y\nproperty double z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n"
      "property list uchar float weights\n"
      "element face 1\n"
      "property list int uint vertex_indices\n"
      "element extra 2\n"
      "property list ushort short data\n"
      "end_header\n";
  const double P[3][3] = {{0, 0, 0}, {1.5, 0, 0}, {0, 2.25, -1}};
  for (const auto& p : P) {
    for (double c : p) put(b, c, true);
    for (unsigned char c : {10, 20, 30, 255}) put(b, c, true);
    put(b, static_cast<unsigned char>(2), true);
    put(b, 0.5f, true);
    put(b, 0.25f, true);
  }
  put(b, static_cast<std::int32_t>(3), true);
  for (std::uint32_t i : {0u, 1u, 2u}) put(b, i, true);
  for (int e = 0; e < 2; ++e) {
    put(b, static_cast<std::uint16_t>(1), true);
    put(b, static_cast<std::int16_t>(-7), true);
  }
  const SurfaceMesh m = read_mesh(write_file(dir, "be.ply", b));
  REQUIRE(m.num_vertices() == 3);
  REQUIRE(m.num_faces() == 1);
  CHECK(m.V.row(2) == Eigen::RowVector3d(0, 2.25, -1));
  CHECK(m.F.row(0) == Eigen::RowVector3i(0, 1, 2));
  REQUIRE(m.has_vertex_colors());
  CHECK(m.VC(1, 1) == 20.0 / 255.0);
}

TEST_CASE("point sets read with require_faces = false", "[io]") {
  MeshReadOptions opt;
  opt.require_faces = false;
  const SurfaceMesh cloud = read_mesh(shared_data("pointclouds/cgal/hippo1.ply"), opt);
  CHECK(cloud.num_vertices() == 6104);
  CHECK(cloud.num_faces() == 0);
  CHECK(cloud.N.rows() == 6104);
  CHECK_THROWS_AS(read_mesh(shared_data("pointclouds/cgal/hippo1.ply")), skelsym::InvalidInput);
}

TEST_CASE("STL ASCII: vertices merged in first-occurrence order, several solids", "[io]") {
  const std::string dir = scratch_dir("io_stl_ascii");
  const std::string path = write_file(dir, "a.stl",
      "solid first\n"
      " facet normal 0 0 1\n  outer loop\n"
      "   vertex 1 0 0\n   vertex 0 1 0\n   vertex 0 0 0\n"
      "  endloop\n endfacet\n"
      "endsolid first\n"
      "solid second\n"
      " facet normal 0 0 -1\n  outer loop\n"
      "   vertex 1 0 0\n   vertex 1 1 0\n   vertex 0 1 0\n"
      "  endloop\n endfacet\n"
      "endsolid second\n");
  const SurfaceMesh m = read_mesh(path);
  REQUIRE(m.num_vertices() == 4);
  REQUIRE(m.num_faces() == 2);
  CHECK(m.V.row(0) == Eigen::RowVector3d(1, 0, 0));
  CHECK(m.V.row(3) == Eigen::RowVector3d(1, 1, 0));
  CHECK(m.F.row(0) == Eigen::RowVector3i(0, 1, 2));
  CHECK(m.F.row(1) == Eigen::RowVector3i(0, 3, 1));
  CHECK(!m.has_normals());  // facet normals are not kept
}

TEST_CASE("STL binary is detected by size even with a 'solid' header", "[io]") {
  const std::string dir = scratch_dir("io_stl_binary");
  std::string b = "solid but actually binary";
  b.resize(80, ' ');
  put(b, static_cast<std::uint32_t>(2), false);
  const float tri[2][9] = {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {1, 0, 0, 1, 1, 0, -0.0f, 1, 0}};
  for (const auto& t : tri) {
    for (int k = 0; k < 3; ++k) put(b, 0.0f, false);
    for (float c : t) put(b, c, false);
    put(b, static_cast<std::uint16_t>(0), false);
  }
  const SurfaceMesh m = read_mesh(write_file(dir, "b.stl", b));
  CHECK(m.num_vertices() == 4);  // -0.0 and 0.0 are the same position
  CHECK(m.num_faces() == 2);
  CHECK(m.F.row(1) == Eigen::RowVector3i(1, 3, 2));
}

TEST_CASE("MEDIT: Triangles kept, other blocks skipped", "[io]") {
  const std::string dir = scratch_dir("io_medit");
  const std::string path = write_file(dir, "t.mesh",
      "MeshVersionFormatted 1\n"
      "# comment\n"
      "Dimension\n3\n"
      "Vertices\n4\n0 0 0 1\n1 0 0 1\n0 1 0 1\n0 0 1 1\n"
      "Edges\n1\n1 2 0\n"
      "Triangles\n4\n1 3 2 0\n1 2 4 0\n2 3 4 0\n1 4 3 0\n"
      "Tetrahedra\n1\n1 2 3 4 0\n"
      "End\n");
  const SurfaceMesh m = read_mesh(path);
  CHECK(m.num_vertices() == 4);
  REQUIRE(m.num_faces() == 4);
  CHECK(m.F.row(0) == Eigen::RowVector3i(0, 2, 1));
  CHECK_THROWS_AS(read_mesh(write_file(dir, "u.mesh",
                      "MeshVersionFormatted 1\nDimension 3\nFancyBlock\n1\n1 2\nEnd\n")),
                  skelsym::IoError);
}
