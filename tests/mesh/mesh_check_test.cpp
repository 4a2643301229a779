// check_mesh, face_components, extract_faces on meshes built in code (known topology).

#include <catch2/catch.hpp>

#include "mesh/mesh_test_shapes.h"
#include "skelsym/core/exceptions.h"
#include "skelsym/mesh/mesh_check.h"

using namespace skelsym;
using namespace skelsym::test;

TEST_CASE("check_mesh: closed surfaces of known genus", "[mesh]") {
  const MeshCheck tet = check_mesh(tetrahedron());
  CHECK(tet.num_edges == 6);
  CHECK(tet.components == 1);
  CHECK(tet.closed);
  CHECK(tet.manifold);
  CHECK(tet.oriented);
  CHECK(tet.euler_characteristic == 2);
  CHECK(tet.genus == 0);
  CHECK(tet.ready_for_skeleton);

  const MeshCheck sphere = check_mesh(icosphere(2));
  CHECK(sphere.num_vertices == 162);
  CHECK(sphere.num_faces == 320);
  CHECK(sphere.genus == 0);
  CHECK(sphere.ready_for_skeleton);

  const MeshCheck ring = check_mesh(torus(12, 8));
  CHECK(ring.genus == 1);
  CHECK(ring.euler_characteristic == 0);
  CHECK(ring.ready_for_skeleton);

  // Two closed components: total genus adds up; still "ready" (MCF accepts several).
  const MeshCheck two = check_mesh(concatenate(torus(12, 8), icosphere(1, Vec3(9, 0, 0))));
  CHECK(two.components == 2);
  CHECK(two.genus == 1);
  CHECK(two.ready_for_skeleton);
}

TEST_CASE("check_mesh: boundaries", "[mesh]") {
  // One face off a tetrahedron: one triangular hole.
  const MeshCheck open = check_mesh(drop_faces(tetrahedron(), [](int f) { return f == 3; }));
  CHECK(open.boundary_edges == 3);
  CHECK(open.boundary_loops == 1);
  CHECK_FALSE(open.closed);
  CHECK(open.genus == -1);
  CHECK_FALSE(open.ready_for_skeleton);
  CHECK(open.manifold);

  // A torus cut open along one meridian ring of faces: two boundary loops.
  const SurfaceMesh ring = torus(12, 8);
  const MeshCheck cut = check_mesh(drop_faces(ring, [](int f) { return f < 2 * 8; }));
  CHECK(cut.boundary_loops == 2);
  CHECK(cut.boundary_edges == 16);
  CHECK(cut.components == 1);
}

TEST_CASE("check_mesh: non-manifold, isolated, degenerate, misoriented", "[mesh]") {
  SECTION("three faces on one edge") {
    const SurfaceMesh m =
        make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}},
                  {{{0, 1, 2}}, {{1, 0, 3}}, {{0, 1, 4}}});
    const MeshCheck c = check_mesh(m);
    CHECK(c.non_manifold_edges == 1);
    CHECK_FALSE(c.closed);
    CHECK_FALSE(c.manifold);
  }
  SECTION("two tetrahedra sharing one vertex (bow tie)") {
    // b = a mirrored through a's vertex 0 (faces flipped to stay outward), sharing that vertex.
    const SurfaceMesh a = tetrahedron();
    SurfaceMesh b = a;
    b.V = (-a.V).rowwise() + 2.0 * a.V.row(0);
    b.F.col(1).swap(b.F.col(2));
    SurfaceMesh m = concatenate(a, b);
    for (int f = 4; f < 8; ++f)
      for (int c = 0; c < 3; ++c)
        if (m.F(f, c) == 4) m.F(f, c) = 0;
    const MeshCheck c = check_mesh(m);
    CHECK(c.non_manifold_vertices == 1);
    CHECK(c.non_manifold_edges == 0);
    CHECK(c.closed);  // no boundary, no edge with > 2 faces
    CHECK_FALSE(c.manifold);
    CHECK(c.isolated_vertices == 1);  // old index 4
    CHECK(c.components == 1);
    CHECK_FALSE(c.ready_for_skeleton);
  }
  SECTION("isolated vertex") {
    SurfaceMesh m = tetrahedron();
    m.V.conservativeResize(5, 3);
    m.V.row(4) << 5, 5, 5;
    const MeshCheck c = check_mesh(m);
    CHECK(c.isolated_vertices == 1);
    CHECK(c.closed);
    CHECK(c.genus == 0);
    CHECK_FALSE(c.ready_for_skeleton);
  }
  SECTION("degenerate faces") {
    SurfaceMesh m = make_mesh({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}},
                              {{{0, 1, 2}}, {{0, 0, 3}}, {{0, 1, 3}}});
    CHECK(check_mesh(m).degenerate_faces == 2);
    // A tiny but well-shaped face is not degenerate: the test is scale-free.
    SurfaceMesh tiny = tetrahedron();
    tiny.V *= 1e-9;
    CHECK(check_mesh(tiny).degenerate_faces == 0);
  }
  SECTION("one face flipped") {
    SurfaceMesh m = tetrahedron();
    std::swap(m.F(0, 1), m.F(0, 2));
    const MeshCheck c = check_mesh(m);
    CHECK(c.inconsistent_edges == 3);
    CHECK_FALSE(c.oriented);
    CHECK(c.closed);
    CHECK_FALSE(c.ready_for_skeleton);
  }
  SECTION("bad index") {
    SurfaceMesh m = tetrahedron();
    m.F(2, 1) = 7;
    CHECK_THROWS_AS(check_mesh(m), InvalidInput);
  }
}

TEST_CASE("face_components and extract_faces", "[mesh]") {
  const SurfaceMesh m = concatenate(icosphere(1), torus(6, 5));
  const std::vector<int> comp = face_components(m);
  REQUIRE(static_cast<int>(comp.size()) == m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) CHECK(comp[f] == (f < 80 ? 0 : 1));

  std::vector<int> torus_faces;
  for (int f = 0; f < m.num_faces(); ++f)
    if (comp[f] == 1) torus_faces.push_back(f);
  std::vector<int> to_input;
  const SurfaceMesh t = extract_faces(m, torus_faces, &to_input);
  CHECK(t.num_vertices() == 30);
  CHECK(t.num_faces() == 60);
  REQUIRE(static_cast<int>(to_input.size()) == 30);
  for (int v = 0; v < 30; ++v) CHECK(t.V.row(v) == m.V.row(to_input[v]));
  CHECK(check_mesh(t).genus == 1);
  CHECK_THROWS_AS(extract_faces(m, {m.num_faces()}), InvalidInput);
}

TEST_CASE("check_mesh summary names the problems", "[mesh]") {
  const MeshCheck open = check_mesh(drop_faces(tetrahedron(), [](int f) { return f == 3; }));
  CHECK(open.summary() == "4 vertices, 3 faces, 1 component, 3 boundary edges in 1 loop");
  CHECK(check_mesh(tetrahedron()).summary() == "4 vertices, 4 faces, 1 component, closed, genus 0");
}
