// check_mesh and repair_for_skeleton on the shared real meshes; counts from SOURCES.md.

#include <catch2/catch.hpp>

#include <string>

#include "skelsym/core/exceptions.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/mesh/mesh_check.h"
#include "skelsym/mesh/repair.h"
#include "support/data_paths.h"

using namespace skelsym;

namespace {

SurfaceMesh load(const std::string& relative) {
  return read_mesh(test::shared_data("meshes/" + relative));
}

/// Repair succeeded: fit for MCF, one piece, vertex maps exact in both directions.
void check_repaired(const SurfaceMesh& input, const SurfaceMesh& out, const RepairReport& r) {
  const MeshCheck c = check_mesh(out);
  INFO(c.summary());
  CHECK(c.ready_for_skeleton);
  CHECK(c.components == 1);
  REQUIRE(static_cast<int>(r.to_input_vertex.size()) == out.num_vertices());
  REQUIRE(static_cast<int>(r.from_input_vertex.size()) == input.num_vertices());
  int created = 0, mismatched = 0;
  for (int v = 0; v < out.num_vertices(); ++v) {
    const int i = r.to_input_vertex[v];
    if (i < 0) {
      ++created;
      continue;
    }
    if (out.V.row(v) != input.V.row(i)) ++mismatched;
    if (r.from_input_vertex[i] < 0) ++mismatched;
  }
  for (int i = 0; i < input.num_vertices(); ++i) {
    const int v = r.from_input_vertex[i];
    if (v >= 0 && out.V.row(v) != input.V.row(i)) ++mismatched;
  }
  CHECK(mismatched == 0);
  CHECK(created == r.added_vertices);
}

}  // namespace

TEST_CASE("check_mesh on real meshes matches SOURCES.md", "[mesh][slow]") {
  struct Expected {
    const char* file;
    int components, boundary_edges, genus;  // genus -1: not closed
  };
  const Expected cases[] = {
      {"cgal/elephant.off", 1, 0, 3},        {"cgal/anchor.off", 1, 0, 4},
      {"cgal/armadillo.off", 1, 0, 0},       {"cgal/couplingdown.off", 1, 0, 9},
      {"cgal/elk.off", 1, 0, 1},             {"libigl/decimated-knight.off", 1, 0, 0},
      {"common3d/horse.ply", 1, 0, 0},       {"libigl/camel_b.obj", 1, 486, -1},
      {"hsis_rigged/cylinder.obj", 1, 40, -1}, {"hsis_rigged/wolf_clean.obj", 3, 128, -1},
      {"tosca_full/cat0.off", 1, 76, -1},    {"libigl/truck.obj", 50, 1388, -1},
  };
  for (const Expected& e : cases) {
    INFO(e.file);
    const MeshCheck c = check_mesh(load(e.file));
    CHECK(c.components == e.components);
    CHECK(c.boundary_edges == e.boundary_edges);
    CHECK(c.genus == e.genus);
    CHECK(c.closed == (e.genus >= 0));
    CHECK(c.ready_for_skeleton == (e.genus >= 0));
  }
  const MeshCheck truck = check_mesh(load("libigl/truck.obj"));
  CHECK(truck.non_manifold_edges == 54);
  CHECK_FALSE(truck.manifold);
}

TEST_CASE("repair closes the open real meshes", "[mesh][slow]") {
  for (const char* file :
       {"libigl/camel_b.obj", "hsis_rigged/cylinder.obj", "tosca_full/cat0.off"}) {
    INFO(file);
    const SurfaceMesh input = load(file);
    SurfaceMesh m = input;
    const RepairReport r = repair_for_skeleton(m, {}, file);
    CHECK(r.changed());
    check_repaired(input, m, r);
  }
}

TEST_CASE("repair of wolf_clean.obj needs keep_largest_component", "[mesh][slow]") {
  const SurfaceMesh input = load("hsis_rigged/wolf_clean.obj");
  SurfaceMesh m = input;
  CHECK_THROWS_WITH(repair_for_skeleton(m, {}, "wolf_clean.obj"),
                    "wolf_clean.obj: 3 connected components; skeleton extraction needs one (use "
                    "--largest-component)");
  RepairOptions o;
  o.keep_largest_component = true;
  const RepairReport r = repair_for_skeleton(m, o, "wolf_clean.obj");
  CHECK(r.components_before == 3);
  CHECK(r.removed_components == 2);
  check_repaired(input, m, r);
  // The body (4889 vertices in SOURCES.md) is what is kept.
  int kept = 0;
  for (int v : r.to_input_vertex) kept += v >= 0;
  CHECK(kept > 4800);
}

TEST_CASE("repair leaves a clean closed mesh unchanged", "[mesh][slow]") {
  const SurfaceMesh input = load("cgal/armadillo.off");
  SurfaceMesh m = input;
  const RepairReport r = repair_for_skeleton(m);
  CHECK_FALSE(r.changed());
  CHECK(m.V == input.V);
  CHECK(m.F == input.F);
  bool identity = true;
  for (int v = 0; v < m.num_vertices(); ++v)
    identity = identity && r.to_input_vertex[v] == v && r.from_input_vertex[v] == v;
  CHECK(identity);
}

TEST_CASE("repair flips the inward-facing horse.ply and keeps its vertices", "[mesh][slow]") {
  const SurfaceMesh input = load("common3d/horse.ply");
  REQUIRE(check_mesh(input).signed_volume < 0);
  SurfaceMesh m = input;
  const RepairReport r = repair_for_skeleton(m, {}, "horse.ply");
  CHECK(r.reversed_orientation);
  CHECK(r.actions.size() == 1);
  CHECK(m.V == input.V);
  CHECK(check_mesh(m).signed_volume > 0);
  CHECK(check_mesh(m).ready_for_skeleton);
}

TEST_CASE("repair is deterministic on a real open mesh", "[mesh][slow]") {
  const SurfaceMesh input = load("libigl/camel_b.obj");
  SurfaceMesh a = input, b = input;
  repair_for_skeleton(a);
  repair_for_skeleton(b);
  CHECK(a.V == b.V);
  CHECK(a.F == b.F);
}
