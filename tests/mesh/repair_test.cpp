// repair_for_skeleton on meshes built in code: every defect alone, reported and fixed, and the
// vertex maps exact.

#include <catch2/catch.hpp>

#include <algorithm>
#include <string>

#include "mesh/mesh_test_shapes.h"
#include "skelsym/core/exceptions.h"
#include "skelsym/mesh/mesh_check.h"
#include "skelsym/mesh/repair.h"

using namespace skelsym;
using namespace skelsym::test;

namespace {

bool has_action(const RepairReport& r, const std::string& prefix) {
  for (const auto& a : r.actions)
    if (a.rfind(prefix, 0) == 0) return true;
  return false;
}

/// The invariants every successful repair must satisfy.
void check_repaired(const SurfaceMesh& input, const SurfaceMesh& out, const RepairReport& r) {
  const MeshCheck c = check_mesh(out);
  CHECK(c.ready_for_skeleton);
  CHECK(c.components == 1);
  REQUIRE(static_cast<int>(r.to_input_vertex.size()) == out.num_vertices());
  REQUIRE(static_cast<int>(r.from_input_vertex.size()) == input.num_vertices());
  CHECK(r.output_vertices == out.num_vertices());
  CHECK(r.output_faces == out.num_faces());
  for (int v = 0; v < out.num_vertices(); ++v) {
    const int i = r.to_input_vertex[v];
    if (i < 0) continue;
    REQUIRE(i < input.num_vertices());
    CHECK(out.V.row(v) == input.V.row(i));  // exact, not approximate
  }
  for (int i = 0; i < input.num_vertices(); ++i) {
    const int v = r.from_input_vertex[i];
    if (v < 0) continue;
    REQUIRE(v < out.num_vertices());
    CHECK(out.V.row(v) == input.V.row(i));
  }
}

/// The icosphere with the fan of vertex 0 removed: one pentagonal hole.
SurfaceMesh sphere_with_hole() {
  const SurfaceMesh s = icosphere(2);
  return drop_faces(s, [&](int f) { return (s.F.row(f).array() == 0).any(); });
}

}  // namespace

TEST_CASE("repair: a clean closed mesh is left untouched", "[mesh]") {
  const SurfaceMesh input = icosphere(2);
  SurfaceMesh m = input;
  const RepairReport r = repair_for_skeleton(m);
  CHECK_FALSE(r.changed());
  CHECK(m.V == input.V);
  CHECK(m.F == input.F);
  for (int v = 0; v < m.num_vertices(); ++v) {
    CHECK(r.to_input_vertex[v] == v);
    CHECK(r.from_input_vertex[v] == v);
  }
  CHECK(r.components_before == 1);
}

TEST_CASE("repair: a clean but inward-facing mesh only gets its faces flipped", "[mesh]") {
  SurfaceMesh input = icosphere(2);
  input.F.col(1).swap(input.F.col(2));
  REQUIRE(check_mesh(input).signed_volume < 0);
  SurfaceMesh m = input;
  const RepairReport r = repair_for_skeleton(m);
  CHECK(r.reversed_orientation);
  CHECK(r.changed());
  CHECK(m.V == input.V);
  CHECK(m.F == icosphere(2).F);
  CHECK(check_mesh(m).signed_volume > 0);
  for (int v = 0; v < m.num_vertices(); ++v) CHECK(r.to_input_vertex[v] == v);
}

TEST_CASE("repair: each defect alone", "[mesh]") {
  const SurfaceMesh sphere = icosphere(2);

  SECTION("duplicated faces, both orientations") {
    SurfaceMesh input = sphere;
    input.F.conservativeResize(input.F.rows() + 2, 3);
    input.F.row(320) = sphere.F.row(10);
    input.F.row(321) << sphere.F(20, 0), sphere.F(20, 2), sphere.F(20, 1);
    SurfaceMesh m = input;
    const RepairReport r = repair_for_skeleton(m, {}, "dup");
    CHECK(r.removed_duplicate_faces == 2);
    CHECK(m.num_faces() == 320);
    CHECK(m.num_vertices() == 162);
    CHECK(has_action(r, "removed 2 duplicate faces"));
    check_repaired(input, m, r);
  }
  SECTION("zero-area flap face and repeated-index face") {
    SurfaceMesh input = sphere;
    const int a = sphere.F(0, 0), b = sphere.F(0, 1);
    input.V.conservativeResize(163, 3);
    input.V.row(162) = 0.5 * (sphere.V.row(a) + sphere.V.row(b));
    input.F.conservativeResize(322, 3);
    input.F.row(320) << a, 162, b;  // collinear corners
    input.F.row(321) << a, a, b;    // repeated index
    SurfaceMesh m = input;
    const RepairReport r = repair_for_skeleton(m);
    CHECK(r.removed_degenerate_faces == 2);
    CHECK(m.num_faces() == 320);
    CHECK(m.num_vertices() == 162);
    CHECK(r.from_input_vertex[162] == -1);
    check_repaired(input, m, r);
  }
  SECTION("isolated vertex") {
    SurfaceMesh input = sphere;
    input.V.conservativeResize(163, 3);
    input.V.row(162) << 7, 7, 7;
    SurfaceMesh m = input;
    const RepairReport r = repair_for_skeleton(m);
    CHECK(r.removed_isolated_vertices == 1);
    CHECK(has_action(r, "removed 1 isolated vertex"));
    CHECK(r.merged_duplicate_vertices == 0);
    CHECK(m.num_vertices() == 162);
    CHECK(r.from_input_vertex[162] == -1);
    check_repaired(input, m, r);
  }
  SECTION("an unused vertex on top of a used one") {
    SurfaceMesh input = sphere;
    input.V.conservativeResize(163, 3);
    const int w = sphere.F(0, 0);
    input.V.row(162) = sphere.V.row(w);
    input.F(0, 0) = 162;  // a used copy of w (w still used by its other faces)
    input.V.conservativeResize(164, 3);
    input.V.row(163) = sphere.V.row(7);  // unused copy of 7
    SurfaceMesh m = input;
    const RepairReport r = repair_for_skeleton(m);
    CHECK(r.merged_duplicate_vertices == 1);
    CHECK(r.removed_isolated_vertices == 1);
    CHECK(r.from_input_vertex[162] == r.from_input_vertex[w]);
    CHECK(r.to_input_vertex[r.from_input_vertex[w]] == std::min(w, 162));
    CHECK(r.from_input_vertex[163] == r.from_input_vertex[7]);  // still recoverable
    CHECK(r.to_input_vertex[r.from_input_vertex[7]] == 7);       // the used one names it
    check_repaired(input, m, r);
  }
  SECTION("vertices split along a seam are merged back") {
    // Give the faces of one hemisphere their own copies of the equator vertices.
    SurfaceMesh input = sphere;
    std::vector<int> copy(162, -1);
    for (int f = 0; f < 320; ++f) {
      if (sphere.V.row(sphere.F(f, 0)).z() + sphere.V.row(sphere.F(f, 1)).z() +
              sphere.V.row(sphere.F(f, 2)).z() <= 0)
        continue;
      for (int c = 0; c < 3; ++c) {
        const int v = sphere.F(f, c);
        if (copy[v] < 0) {
          copy[v] = static_cast<int>(input.V.rows());
          input.V.conservativeResize(input.V.rows() + 1, 3);
          input.V.row(copy[v]) = sphere.V.row(v);
        }
        input.F(f, c) = copy[v];
      }
    }
    REQUIRE_FALSE(check_mesh(input).closed);
    SurfaceMesh m = input;
    const RepairReport r = repair_for_skeleton(m);
    CHECK(r.merged_duplicate_vertices > 0);
    CHECK(m.num_vertices() == 162);
    CHECK(r.filled_holes == 0);
    // Both copies of a vertex find the one output vertex, which names the smaller used one
    // (off the seam the original lost all its faces to the copy).
    std::vector<char> used(input.V.rows(), 0);
    for (int f = 0; f < input.num_faces(); ++f)
      for (int c = 0; c < 3; ++c) used[input.F(f, c)] = 1;
    for (int v = 0; v < 162; ++v) {
      if (copy[v] < 0) continue;
      CHECK(r.from_input_vertex[v] == r.from_input_vertex[copy[v]]);
      CHECK(r.to_input_vertex[r.from_input_vertex[v]] == (used[v] ? v : copy[v]));
    }
    check_repaired(input, m, r);
  }
  SECTION("inconsistently oriented faces") {
    SurfaceMesh input = sphere;
    for (int f = 0; f < 40; ++f) std::swap(input.F(f, 1), input.F(f, 2));
    SurfaceMesh m = input;
    const RepairReport r = repair_for_skeleton(m);
    CHECK(has_action(r, "reoriented"));
    check_repaired(input, m, r);
  }
  SECTION("a hole is filled") {
    const SurfaceMesh input = sphere_with_hole();
    SurfaceMesh m = input;
    const RepairReport r = repair_for_skeleton(m, {}, "holey");
    CHECK(r.filled_holes == 1);
    CHECK(has_action(r, "filled 1 hole"));
    CHECK(r.removed_isolated_vertices == 1);  // the hole's centre vertex lost its faces
    CHECK(m.num_vertices() == 161 + r.added_vertices);
    int created = 0;
    for (int v : r.to_input_vertex) created += v < 0;
    CHECK(created == r.added_vertices);
    check_repaired(input, m, r);
  }
  SECTION("inward-facing open mesh is flipped outward") {
    SurfaceMesh input = sphere_with_hole();
    input.F.col(1).swap(input.F.col(2));
    SurfaceMesh m = input;
    const RepairReport r = repair_for_skeleton(m);
    CHECK(r.reversed_orientation);
    check_repaired(input, m, r);
  }
}

TEST_CASE("repair: several components", "[mesh]") {
  const SurfaceMesh input = concatenate(icosphere(2), icosphere(1, Vec3(5, 0, 0), 0.5));
  SurfaceMesh m = input;
  try {
    repair_for_skeleton(m, {}, "two.off");
    FAIL("no exception");
  } catch (const InvalidInput& e) {
    CHECK(std::string(e.what()) ==
          "two.off: 2 connected components; skeleton extraction needs one (use "
          "--largest-component)");
  }
  CHECK(m.V == input.V);  // untouched on failure
  CHECK(m.F == input.F);

  RepairOptions o;
  o.keep_largest_component = true;
  const RepairReport r = repair_for_skeleton(m, o);
  CHECK(r.components_before == 2);
  CHECK(r.removed_components == 1);
  CHECK(r.removed_component_faces == 80);
  CHECK(m.num_vertices() == 162);
  CHECK(has_action(r, "kept the largest of 2 components"));
  for (int i = 162; i < input.num_vertices(); ++i) CHECK(r.from_input_vertex[i] == -1);
  check_repaired(input, m, r);
}

TEST_CASE("repair: refusals", "[mesh]") {
  SECTION("a hole larger than max_hole_diameter") {
    const SurfaceMesh s = icosphere(2);
    SurfaceMesh m = drop_faces(s, [&](int f) { return s.V(s.F(f, 0), 2) > 0.3; });
    try {
      repair_for_skeleton(m, {}, "cap");
      FAIL("no exception");
    } catch (const InvalidInput& e) {
      const std::string what = e.what();
      CHECK(what.rfind("cap: a hole of", 0) == 0);
      CHECK(what.find("max_hole_diameter 0.25") != std::string::npos);
    }
    RepairOptions o;
    o.max_hole_diameter = 1.0;
    CHECK(repair_for_skeleton(m, o).filled_holes == 1);
    CHECK(check_mesh(m).ready_for_skeleton);
  }
  SECTION("hole filling off") {
    SurfaceMesh m = sphere_with_hole();
    RepairOptions o;
    o.fill_holes = false;
    CHECK_THROWS_WITH(repair_for_skeleton(m, o, "h"),
                      "h: still open after repair: 1 boundary loop left (hole filling is off)");
  }
  SECTION("empty and non-finite") {
    SurfaceMesh empty;
    CHECK_THROWS_AS(repair_for_skeleton(empty), InvalidInput);
    SurfaceMesh nan = icosphere(1);
    nan.V(3, 1) = std::nan("");
    CHECK_THROWS_AS(repair_for_skeleton(nan), InvalidInput);
  }
}

TEST_CASE("repair: deterministic and remeshing", "[mesh]") {
  const SurfaceMesh input = sphere_with_hole();
  SurfaceMesh a = input, b = input;
  const RepairReport ra = repair_for_skeleton(a);
  const RepairReport rb = repair_for_skeleton(b);
  CHECK(a.V == b.V);
  CHECK(a.F == b.F);
  CHECK(ra.to_input_vertex == rb.to_input_vertex);

  SurfaceMesh coarse = icosphere(0);
  RepairOptions o;
  o.remesh_edge_length = 0.1;
  const RepairReport r = repair_for_skeleton(coarse, o);
  CHECK(r.remeshed);
  CHECK(coarse.num_vertices() > 100);
  CHECK(check_mesh(coarse).ready_for_skeleton);
}
