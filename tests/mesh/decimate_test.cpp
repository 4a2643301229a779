// The decimated proxy that large meshes are skeletonized on: a closed manifold of the input's
// topology and shape, made of input vertices, the same on every run; the boundary of an open
// mesh stays as it is; every input vertex is assigned to a nearby proxy vertex.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "skelsym/core/exceptions.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/mesh/decimate.h"
#include "skelsym/mesh/mesh_check.h"
#include "support/data_paths.h"

using namespace skelsym;

namespace {

SurfaceMesh load(const std::string& relative) { return read_mesh(test::shared_data("meshes/" + relative)); }

double mean_edge(const SurfaceMesh& m) {
  double sum = 0;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) sum += (m.V.row(m.F(f, k)) - m.V.row(m.F(f, (k + 1) % 3))).norm();
  return sum / (3.0 * m.num_faces());
}

}  // namespace

TEST_CASE("decimation keeps a closed manifold of the input's genus and shape, made of input vertices",
          "[mesh][decimate][slow]") {
  struct Case {
    const char* file;
    int target;
  };
  for (const Case& c : {Case{"cgal/armadillo.off", 5000}, Case{"common3d/horse.ply", 20000},
                        Case{"cgal/elephant.off", 2000}, Case{"cgal/couplingdown.off", 3000}}) {
    INFO(c.file);
    const SurfaceMesh input = load(c.file);
    const MeshCheck before = check_mesh(input);
    const DecimateResult r = decimate(input, {c.target});
    const MeshCheck after = check_mesh(r.proxy);
    INFO(after.summary());
    // Each collapse removes two faces, and a closed mesh stops only at the target.
    CHECK(r.proxy.num_faces() <= c.target);
    CHECK(r.proxy.num_faces() >= c.target - 1);
    CHECK(after.closed);
    CHECK(after.manifold);
    CHECK(after.oriented);
    CHECK(after.components == 1);
    CHECK(after.genus == before.genus);
    CHECK(after.degenerate_faces == 0);
    // Same orientation and nearly the same volume: no face turned over, no part lost.
    CHECK(after.signed_volume * before.signed_volume > 0);
    const double volume_change = std::abs(after.signed_volume / before.signed_volume - 1);
    WARN(c.file << ": volume change " << 100 * volume_change << "%");
    CHECK(volume_change < 0.02);
    // Proxy vertices are input vertices, each once, at exactly their input positions.
    REQUIRE(static_cast<int>(r.proxy_to_input.size()) == r.proxy.num_vertices());
    std::vector<int> sources = r.proxy_to_input;
    std::sort(sources.begin(), sources.end());
    CHECK(std::adjacent_find(sources.begin(), sources.end()) == sources.end());
    int moved = 0;
    for (int v = 0; v < r.proxy.num_vertices(); ++v)
      if (r.proxy.V.row(v) != input.V.row(r.proxy_to_input[static_cast<std::size_t>(v)])) ++moved;
    CHECK(moved == 0);
    // Every input vertex goes to a proxy vertex near it, within a few of the proxy's edges.
    REQUIRE(static_cast<int>(r.input_to_proxy.size()) == input.num_vertices());
    double farthest = 0;
    for (int i = 0; i < input.num_vertices(); ++i) {
      const int p = r.input_to_proxy[static_cast<std::size_t>(i)];
      REQUIRE(p >= 0);
      REQUIRE(p < r.proxy.num_vertices());
      farthest = std::max(farthest, (input.V.row(i) - r.proxy.V.row(p)).norm());
    }
    const double edge = mean_edge(r.proxy);
    WARN(c.file << ": farthest input vertex from its proxy vertex " << farthest / edge << " proxy edges");
    CHECK(farthest < 4 * edge);
  }
}

TEST_CASE("decimation gives the same proxy on every run", "[mesh][decimate]") {
  const SurfaceMesh input = load("cgal/man.off");
  const DecimateResult a = decimate(input, {4000});
  const DecimateResult b = decimate(input, {4000});
  CHECK(a.proxy.F == b.proxy.F);
  CHECK(a.proxy_to_input == b.proxy_to_input);
  CHECK(a.input_to_proxy == b.input_to_proxy);
}

TEST_CASE("decimation leaves the boundary of an open mesh as it is", "[mesh][decimate]") {
  const SurfaceMesh input = load("libigl/camel_b.obj");
  const MeshCheck before = check_mesh(input);
  REQUIRE(before.boundary_edges > 0);
  const DecimateResult r = decimate(input, {4000});
  const MeshCheck after = check_mesh(r.proxy);
  CHECK(r.proxy.num_faces() <= 4000);
  CHECK(after.manifold);
  CHECK(after.boundary_edges == before.boundary_edges);
  CHECK(after.boundary_loops == before.boundary_loops);
}

TEST_CASE("decimation refuses a non-manifold mesh", "[mesh][decimate]") {
  SurfaceMesh m;
  m.V.resize(5, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1;
  m.F.resize(3, 3);
  m.F << 0, 1, 2, 0, 1, 3, 0, 1, 4;  // edge 0-1 in three faces
  CHECK_THROWS_AS(decimate(m, {2}), InvalidInput);
}
