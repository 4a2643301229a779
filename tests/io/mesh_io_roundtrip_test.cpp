// Write-then-read keeps geometry and attributes exactly (ASCII numbers are shortest
// round-trip text, binary PLY stores doubles), and writing is deterministic.

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

#include "skelsym/core/exceptions.h"
#include "skelsym/io/mesh_io.h"
#include "support/data_paths.h"

using skelsym::MeshWriteOptions;
using skelsym::read_mesh;
using skelsym::SurfaceMesh;
using skelsym::write_mesh;
using skelsym::test::scratch_dir;
using skelsym::test::shared_data;

namespace {

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

MeshWriteOptions binary(bool b) {
  MeshWriteOptions o;
  o.binary = b;
  return o;
}

// A small mesh carrying every attribute, with values that do not survive float or 8-bit
// storage, so a lossy writer is caught.
SurfaceMesh attributed_mesh() {
  SurfaceMesh m;
  m.V.resize(4, 3);
  m.V << 0.1, 0.2, 0.3, 1.0 / 3.0, -2e-17, 5.0, -7.25, 1e300, 2.0, 0.0, -0.0, 123456789.123;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 0, 2, 3;
  m.VC.resize(4, 4);
  m.VC << 0.1, 0.2, 0.3, 1.0, 0.7, 0.0, 1.0, 0.5, 1.0 / 3.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0;
  m.FC.resize(2, 4);
  m.FC << 1.0, 0.0, 0.0, 1.0, 0.0, 128.0 / 255.0, 1.0, 1.0;
  m.UV.resize(4, 2);
  m.UV << 0.0, 0.1, 0.9, 0.3, 1.0 / 7.0, 1.0, 0.25, 0.75;
  m.FUV = m.F;
  m.N.resize(4, 3);
  m.N << 0, 0, 1, 0, 1, 0, 1, 0, 0, 0.6, 0.8, 0;
  m.FN = m.F;
  return m;
}

void check_geometry(const SurfaceMesh& a, const SurfaceMesh& b) {
  REQUIRE(a.num_vertices() == b.num_vertices());
  REQUIRE(a.num_faces() == b.num_faces());
  CHECK(a.V == b.V);
  CHECK(a.F == b.F);
}

}  // namespace

TEST_CASE("OFF round trip keeps dino's COFF colours", "[io]") {
  const std::string dir = scratch_dir("io_rt_off");
  for (const char* f : {"meshes/cgal/dino.off", "meshes/cgal/cactus.off"}) {
    INFO(f);
    const SurfaceMesh a = read_mesh(shared_data(f));
    REQUIRE(a.has_vertex_colors());
    const std::string out = dir + "/out.off";
    write_mesh(out, a);
    CHECK(file_bytes(out).rfind("COFF\n", 0) == 0);
    const SurfaceMesh b = read_mesh(out);
    check_geometry(a, b);
    CHECK(a.VC == b.VC);
  }
}

TEST_CASE("every format round-trips real meshes exactly", "[io]") {
  const std::string dir = scratch_dir("io_rt_real");
  const SurfaceMesh horse = read_mesh(shared_data("meshes/common3d/horse.ply"));
  const SurfaceMesh spot = read_mesh(shared_data("meshes/common3d/spot.obj"));
  const SurfaceMesh chair = read_mesh(shared_data("meshes/thingi/chair.obj"));
  const SurfaceMesh armadillo = read_mesh(shared_data("meshes/cgal/armadillo.off"));

  SECTION("PLY ASCII and binary keep per-vertex normals") {
    for (bool bin : {false, true}) {
      INFO("binary " << bin);
      write_mesh(dir + "/horse.ply", horse, binary(bin));
      const SurfaceMesh b = read_mesh(dir + "/horse.ply");
      check_geometry(horse, b);
      CHECK(horse.N == b.N);
      CHECK(b.FN == b.F);
    }
  }
  SECTION("OFF keeps per-vertex normals as NOFF") {
    write_mesh(dir + "/horse.off", horse);
    const SurfaceMesh b = read_mesh(dir + "/horse.off");
    check_geometry(horse, b);
    CHECK(horse.N == b.N);
  }
  SECTION("OBJ keeps UV seams, normals and materials") {
    write_mesh(dir + "/spot.obj", spot);
    const SurfaceMesh b = read_mesh(dir + "/spot.obj");
    check_geometry(spot, b);
    CHECK(spot.UV == b.UV);
    CHECK(spot.FUV == b.FUV);
    write_mesh(dir + "/chair.obj", chair);
    const SurfaceMesh c = read_mesh(dir + "/chair.obj");
    check_geometry(chair, c);
    CHECK(chair.N == c.N);
    CHECK(chair.FN == c.FN);
    CHECK(c.material_library == chair.material_library);
    CHECK(c.materials == chair.materials);
    CHECK(c.face_material == chair.face_material);
  }
  SECTION("STL ASCII keeps positions exactly, binary to float precision") {
    for (bool bin : {false, true}) {
      INFO("binary " << bin);
      write_mesh(dir + "/a.stl", armadillo, binary(bin));
      const SurfaceMesh b = read_mesh(dir + "/a.stl");
      REQUIRE(b.num_faces() == armadillo.num_faces());
      CHECK(b.num_vertices() == armadillo.num_vertices());  // merging restores sharing
      bool same = true;
      for (int f = 0; f < b.num_faces() && same; ++f) {
        for (int k = 0; k < 3; ++k) {
          for (int d = 0; d < 3; ++d) {
            const double orig = armadillo.V(armadillo.F(f, k), d);
            const double want = bin ? static_cast<double>(static_cast<float>(orig)) : orig;
            same = same && b.V(b.F(f, k), d) == want;
          }
        }
      }
      CHECK(same);
      // A mesh read from STL comes back identical, vertex order included.
      write_mesh(dir + "/b.stl", b, binary(bin));
      check_geometry(b, read_mesh(dir + "/b.stl"));
    }
  }
}

TEST_CASE("all attributes survive the formats that can hold them", "[io]") {
  const std::string dir = scratch_dir("io_rt_attributes");
  const SurfaceMesh a = attributed_mesh();
  for (bool bin : {false, true}) {
    INFO("PLY binary " << bin);
    write_mesh(dir + "/a.ply", a, binary(bin));
    const SurfaceMesh b = read_mesh(dir + "/a.ply");
    check_geometry(a, b);
    CHECK(a.VC == b.VC);
    CHECK(a.FC == b.FC);
    CHECK(a.UV == b.UV);
    CHECK(a.N == b.N);
  }
  {
    write_mesh(dir + "/a.off", a);
    CHECK(file_bytes(dir + "/a.off").rfind("STCNOFF\n", 0) == 0);
    const SurfaceMesh b = read_mesh(dir + "/a.off");
    check_geometry(a, b);
    CHECK(a.VC == b.VC);
    CHECK(a.FC == b.FC);
    CHECK(a.UV == b.UV);
    CHECK(a.N == b.N);
  }
  {
    skelsym::MeshWriteReport report;
    SurfaceMesh opaque = a;
    opaque.VC.col(3).setOnes();  // OBJ colours have no alpha
    opaque.materials = {"skin", "bone"};
    opaque.face_material = {1, -1};  // -1 after a material: written as a bare usemtl
    opaque.material_library = "body.mtl";
    write_mesh(dir + "/a.obj", opaque, {}, &report);
    CHECK(report.warnings.size() == 1);  // face colours lost
    const SurfaceMesh b = read_mesh(dir + "/a.obj");
    check_geometry(a, b);
    CHECK(opaque.VC == b.VC);
    CHECK(a.UV == b.UV);
    CHECK(a.FUV == b.FUV);
    CHECK(a.N == b.N);
    CHECK(b.materials == std::vector<std::string>{"bone"});
    CHECK(b.face_material == std::vector<int>{0, -1});
    CHECK(b.material_library == "body.mtl");
  }
}

TEST_CASE("writing is deterministic and honours precision", "[io]") {
  const std::string dir = scratch_dir("io_rt_determinism");
  SurfaceMesh a = attributed_mesh();
  CHECK_THROWS_AS(write_mesh(dir + "/float.stl", a, binary(true)), skelsym::InvalidInput);
  a.V(2, 1) = 1e30;  // 1e300 does not fit binary STL's floats
  for (const char* ext : {"obj", "off", "ply", "stl"}) {
    for (bool bin : {false, true}) {
      INFO(ext << " binary " << bin);
      const std::string p1 = dir + "/one." + ext, p2 = dir + "/two." + ext;
      // Write, read back, write again: the same bytes (also for STL, whose reader renumbers
      // vertices, and binary STL, whose floats are already rounded the second time).
      write_mesh(p1, a, binary(bin));
      write_mesh(p2, read_mesh(p1), binary(bin));
      CHECK(file_bytes(p1) == file_bytes(p2));
      write_mesh(p2, a, binary(bin));
      CHECK(file_bytes(p1) == file_bytes(p2));
    }
  }
  MeshWriteOptions coarse;
  coarse.precision = 3;
  write_mesh(dir + "/coarse.off", a, coarse);
  const SurfaceMesh c = read_mesh(dir + "/coarse.off");
  CHECK(c.V(0, 0) == 0.1);
  CHECK(c.V(1, 0) == 0.333);
}

TEST_CASE("triangulated polygons round-trip as triangles", "[io]") {
  const std::string dir = scratch_dir("io_rt_quads");
  const SurfaceMesh q = read_mesh(shared_data("meshes/libigl/horse_quad.obj"));
  write_mesh(dir + "/q.obj", q);
  skelsym::MeshReadReport report;
  const SurfaceMesh b = read_mesh(dir + "/q.obj", {}, &report);
  check_geometry(q, b);
  CHECK(report.triangulated_polygons == 0);
  CHECK(b.face_source.empty());  // face_source is not stored in files
}
