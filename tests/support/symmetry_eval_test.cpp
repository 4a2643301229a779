// The evaluation helpers of the symmetrization tests, checked on analytic surfaces, the real
// TOSCA / KIDS ground truth and generated figures with known asymmetry (docs/symmetry_eval.md).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <iostream>
#include <queue>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "mesh/mesh_test_shapes.h"
#include "skelsym/core/exceptions.h"
#include "skelsym/io/mesh_io.h"
#include "support/data_paths.h"
#include "support/figure_generator.h"
#include "support/symmetry_eval.h"

using namespace skelsym;
using namespace skelsym::test;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Latitude-longitude sphere: long thin triangles near the poles, the hard case for geodesics.
SurfaceMesh uv_sphere(int n_lat, int n_lon) {
  std::vector<Vec3> v = {{0, 0, 1}};
  for (int i = 1; i < n_lat; ++i)
    for (int j = 0; j < n_lon; ++j) {
      const double th = kPi * i / n_lat, ph = 2 * kPi * j / n_lon;
      v.emplace_back(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
    }
  v.emplace_back(0, 0, -1);
  const int south = static_cast<int>(v.size()) - 1;
  auto id = [&](int i, int j) { return 1 + (i - 1) * n_lon + (j % n_lon); };
  std::vector<std::array<int, 3>> f;
  for (int j = 0; j < n_lon; ++j) f.push_back({{0, id(1, j), id(1, j + 1)}});
  for (int i = 1; i + 1 < n_lat; ++i)
    for (int j = 0; j < n_lon; ++j) {
      f.push_back({{id(i, j), id(i + 1, j), id(i + 1, j + 1)}});
      f.push_back({{id(i, j), id(i + 1, j + 1), id(i, j + 1)}});
    }
  for (int j = 0; j < n_lon; ++j) f.push_back({{south, id(n_lat - 1, j + 1), id(n_lat - 1, j)}});
  return make_mesh(v, f);
}

// Open cylinder of radius 1, height h, with each grid quad split along a random diagonal
// (fixed seed) so that the edges do not line up with geodesics.
SurfaceMesh cylinder(int n_theta, int n_z, double h, std::uint32_t seed) {
  std::vector<Vec3> v;
  for (int k = 0; k <= n_z; ++k)
    for (int j = 0; j < n_theta; ++j) {
      const double ph = 2 * kPi * j / n_theta;
      v.emplace_back(std::cos(ph), std::sin(ph), h * k / n_z);
    }
  std::mt19937 rng(seed);
  auto id = [&](int k, int j) { return k * n_theta + (j % n_theta); };
  std::vector<std::array<int, 3>> f;
  for (int k = 0; k < n_z; ++k)
    for (int j = 0; j < n_theta; ++j) {
      const int a = id(k, j), b = id(k, j + 1), c = id(k + 1, j + 1), d = id(k + 1, j);
      if (rng() & 1u) {
        f.push_back({{a, b, c}});
        f.push_back({{a, c, d}});
      } else {
        f.push_back({{a, b, d}});
        f.push_back({{b, c, d}});
      }
    }
  return make_mesh(v, f);
}

double sphere_distance(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

double cylinder_distance(const Vec3& a, const Vec3& b) {
  double dth = std::abs(std::atan2(a.y(), a.x()) - std::atan2(b.y(), b.x()));
  dth = std::min(dth, 2 * kPi - dth);
  return std::hypot(dth, a.z() - b.z());
}

// Plain Dijkstra along edges, the baseline the solver must beat.
std::vector<double> edge_dijkstra(const SurfaceMesh& m, int source) {
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(m.num_vertices()));
  for (int f = 0; f < m.num_faces(); ++f)
    for (int c = 0; c < 3; ++c)
      adj[m.F(f, c)].push_back(m.F(f, (c + 1) % 3)), adj[m.F(f, (c + 1) % 3)].push_back(m.F(f, c));
  std::vector<double> d(static_cast<std::size_t>(m.num_vertices()), 1e300);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  d[source] = 0;
  q.emplace(0.0, source);
  while (!q.empty()) {
    const auto [dv, v] = q.top();
    q.pop();
    if (dv > d[v]) continue;
    for (const int w : adj[v]) {
      const double c = dv + (m.V.row(v) - m.V.row(w)).norm();
      if (c < d[w]) d[w] = c, q.emplace(c, w);
    }
  }
  return d;
}

struct ErrorStats {
  double mean_rel = 0.0;  // mean of (computed - true) / true
  double max_abs_rel = 0.0;
  double min_rel = 0.0;
};

// Relative errors over the vertices farther than `min_dist` from the source.
template <class Truth>
ErrorStats relative_errors(const SurfaceMesh& m, const std::vector<double>& d, int source,
                           double min_dist, Truth truth) {
  ErrorStats s;
  int n = 0;
  s.min_rel = 1e300;
  for (int v = 0; v < m.num_vertices(); ++v) {
    const double t = truth(m.V.row(source).transpose(), m.V.row(v).transpose());
    if (t < min_dist) continue;
    const double rel = (d[v] - t) / t;
    s.mean_rel += rel;
    s.max_abs_rel = std::max(s.max_abs_rel, std::abs(rel));
    s.min_rel = std::min(s.min_rel, rel);
    ++n;
  }
  s.mean_rel /= n;
  return s;
}

// The nearest vertex to each vertex's mirror image in x = 0: an extrinsic symmetric map.
std::vector<int> extrinsic_mirror_map(const SurfaceMesh& m) {
  // Sorting by x and scanning a window would be faster; a brute force over a 5k mesh is fine.
  std::vector<int> sym(static_cast<std::size_t>(m.num_vertices()));
  for (int i = 0; i < m.num_vertices(); ++i) {
    const Eigen::RowVector3d q(-m.V(i, 0), m.V(i, 1), m.V(i, 2));
    (m.V.rowwise() - q).rowwise().squaredNorm().minCoeff(&sym[i]);
  }
  return sym;
}

std::vector<int> identity_map(int n) {
  std::vector<int> s(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) s[i] = i;
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

TEST_CASE("geodesics match analytic distances on spheres and a cylinder",
          "[support][eval][geodesic]") {
  SECTION("icosphere, 10242 vertices") {
    const SurfaceMesh m = icosphere(5);
    const std::vector<double> d = mesh_geodesic_from(m, {0});
    const ErrorStats e = relative_errors(m, d, 0, 0.1, sphere_distance);
    const ErrorStats base = relative_errors(m, edge_dijkstra(m, 0), 0, 0.1, sphere_distance);
    WARN("icosphere: mean rel error " << e.mean_rel << ", max |rel| " << e.max_abs_rel << ", min "
                                      << e.min_rel << "; edge Dijkstra mean " << base.mean_rel);
    CHECK(std::abs(e.mean_rel) < 0.01);
    CHECK(e.max_abs_rel < 0.03);
    CHECK(base.mean_rel > 3 * std::abs(e.mean_rel));  // the solver is much better than edges
  }
  SECTION("latitude-longitude sphere with pole slivers, source on the equator and at a pole") {
    const SurfaceMesh m = uv_sphere(60, 120);
    for (const int source : {0, 1 + 29 * 120 + 7}) {
      const std::vector<double> d = mesh_geodesic_from(m, {source});
      const ErrorStats e = relative_errors(m, d, source, 0.1, sphere_distance);
      WARN("uv sphere, source " << source << ": mean rel error " << e.mean_rel << ", max |rel| "
                                << e.max_abs_rel);
      CHECK(std::abs(e.mean_rel) < 0.02);
      CHECK(e.max_abs_rel < 0.05);
    }
  }
  SECTION("cylinder with random diagonals") {
    const SurfaceMesh m = cylinder(96, 60, 4.0, 3);
    const int source = 30 * 96;  // mid-height
    const std::vector<double> d = mesh_geodesic_from(m, {source});
    const ErrorStats e = relative_errors(m, d, source, 0.2, cylinder_distance);
    const ErrorStats base =
        relative_errors(m, edge_dijkstra(m, source), source, 0.2, cylinder_distance);
    WARN("cylinder: mean rel error " << e.mean_rel << ", max |rel| " << e.max_abs_rel
                                     << "; edge Dijkstra mean " << base.mean_rel);
    CHECK(std::abs(e.mean_rel) < 0.02);
    CHECK(e.max_abs_rel < 0.05);
    CHECK(base.mean_rel > 3 * std::abs(e.mean_rel));
  }
}

TEST_CASE("geodesic queries: several sources, radius and target early exits, errors",
          "[support][eval][geodesic]") {
  const SurfaceMesh m = icosphere(4);
  GeodesicSolver solver(m);
  const std::vector<double> full = solver.distances({0});
  const int all = solver.last_settled();
  CHECK(all == m.num_vertices());
  const int antipode = static_cast<int>(std::max_element(full.begin(), full.end()) - full.begin());
  CHECK(full[antipode] == Approx(kPi).epsilon(0.02));  // the inscribed polyhedron is shorter

  // Two sources: the minimum of the two single-source fields (up to the update order).
  const std::vector<double> other = solver.distances({antipode});
  const std::vector<double> both = solver.distances({0, antipode});
  for (int v = 0; v < m.num_vertices(); ++v)
    CHECK(both[v] == Approx(std::min(full[v], other[v])).margin(0.02));

  // A bounded query settles only the small disc and leaves the rest at +inf.
  const std::vector<double> near = solver.distances({0}, 0.3);
  CHECK(solver.last_settled() < all / 20);
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (full[v] <= 0.29) CHECK(near[v] == Approx(full[v]));
    if (full[v] > 0.31) CHECK(std::isinf(near[v]));
  }
  solver.query({0}, 0.3);  // the same, read without a #V-sized copy
  CHECK(solver.settled_distance(0) == 0.0);
  CHECK(std::isinf(solver.settled_distance(antipode)));
  // A target query stops once the target is known, with the same value.
  const int mid = static_cast<int>(
      std::min_element(full.begin(), full.end(),
                       [](double a, double b) { return std::abs(a - 1.0) < std::abs(b - 1.0); }) -
      full.begin());
  CHECK(solver.distance({0}, mid) == Approx(full[mid]));
  CHECK(solver.last_settled() < all / 2);
  CHECK(std::isinf(solver.distance({0}, mid, 0.5)));

  // Unreachable vertices (a second component) stay at +inf.
  SurfaceMesh two = m;
  two.V.conservativeResize(m.num_vertices() + 3, 3);
  two.V.bottomRows(3) << 5, 0, 0, 6, 0, 0, 5, 1, 0;
  two.F.conservativeResize(m.num_faces() + 1, 3);
  two.F.bottomRows(1) << m.num_vertices(), m.num_vertices() + 1, m.num_vertices() + 2;
  const std::vector<double> d2 = mesh_geodesic_from(two, {0});
  CHECK(std::isinf(d2[m.num_vertices() + 1]));

  CHECK_THROWS_AS(solver.distances({}), InvalidInput);
  CHECK_THROWS_AS(solver.distances({m.num_vertices()}), InvalidInput);
  CHECK_THROWS_AS(solver.distance({0}, -1), InvalidInput);
}

// Timing is reported, not asserted (speed is measured by benchmarks, not by timed tests).
TEST_CASE("geodesic timing on a 5k-vertex mesh", "[.support-timing]") {
  const SurfaceMesh m = read_mesh(shared_data("meshes/tosca_5k/cat0.off"));
  GeodesicSolver solver(m);
  constexpr int runs = 50;
  double checksum = 0.0;
  // Processor time, not wall time: the test machines are shared.
  const std::clock_t t0 = std::clock();
  for (int r = 0; r < runs; ++r) checksum += solver.distances({(r * 97) % m.num_vertices()})[0];
  const double ms = 1000.0 * static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC / runs;
  WARN("single-source geodesics on " << m.num_vertices() << " vertices: " << ms
                                     << " ms CPU per query");
  CHECK(std::isfinite(checksum));
}

// ---------------------------------------------------------------------------------------------

TEST_CASE("TOSCA 5k ground-truth pairs load for every shape", "[support][eval][gt]") {
  for (const char* shape :
       {"cat0", "cat1", "centaur0", "david0", "david1", "dog0", "horse0", "horse5", "michael0",
        "victoria0", "victoria1", "wolf0", "wolf1", "8_gorilla_01", "8_man_01", "8_woman_01"}) {
    const std::string base = shared_data(std::string("meshes/tosca_5k/") + shape);
    const SurfaceMesh m = read_mesh(base + ".off");
    const auto pairs = read_tosca_5k_pairs(base, m.num_vertices());
    INFO(shape);
    CHECK(pairs.size() == (std::string(shape).rfind("8_", 0) == 0 ? 900u : 5000u));
    // A self-symmetry: the pairs' displacement mostly along the lateral (x) axis in pose 0.
    int on_plane = 0;
    for (const auto& p : pairs) on_plane += p[0] == p[1];
    CHECK(on_plane < static_cast<int>(pairs.size()) / 10);
  }
}

TEST_CASE("full TOSCA and KIDS symmetry maps load and are near-involutions",
          "[support][eval][gt]") {
  struct Case {
    const char* sym;
    const char* mesh;
  };
  for (const Case c : {Case{"meshes/tosca_full/cat.sym", "meshes/tosca_full/cat0.off"},
                       Case{"meshes/tosca_full/michael.sym", "meshes/tosca_full/michael1.off"},
                       Case{"meshes/tosca_full/wolf.sym", "meshes/tosca_5k/wolf0.off"},
                       Case{"meshes/kids/sym.txt", "meshes/kids/0001.isometry.1.off"}}) {
    INFO(c.sym);
    const SurfaceMesh m = read_mesh(shared_data(c.mesh));
    const std::vector<int> sym = read_tosca_full_sym(shared_data(c.sym), m.num_vertices());
    CHECK(static_cast<int>(sym.size()) == m.num_vertices());
    // Not every file is an exact involution (michael, wolf: sym[sym[i]] is often a
    // neighbour of i), so "near" is measured on the surface: sym∘sym scored against identity.
    std::vector<int> twice(sym.size());
    for (std::size_t i = 0; i < sym.size(); ++i) twice[i] = sym[sym[i]];
    const SymmetryMapScore back =
        score_symmetric_map(m, twice, pairs_from_map(identity_map(m.num_vertices())), 0.01);
    const double viol = involution_violation(sym);
    WARN(c.sym << ": involution violation " << viol << "; sym(sym(i)) within 0.01 of i: "
               << back.fraction_within << ", within 0.02: " << back.curve_fraction[1]
               << ", within 0.05: " << back.curve_fraction[4] << ", mean distance "
               << back.mean_error << ", median " << back.median_error);
    // Measured: cat, kids exact; michael 0.27 / 88% / 96.9% / 0.0052; wolf 0.31 / 92% / 99.9% /
    // 0.0024.
    CHECK(viol < 0.35);
    CHECK(back.median_error == 0.0);
    CHECK(back.curve_fraction[4] > 0.95);  // within 0.05
    CHECK(back.mean_error < 0.01);
    CHECK(involution_violation(identity_map(m.num_vertices())) == 0.0);
  }
}

TEST_CASE("bad ground-truth files are refused with the file and line", "[support][eval][gt]") {
  const std::string dir = scratch_dir("symmetry_eval_gt");
  write_file(dir, "ok.vts", "1\n2\n3\n");
  write_file(dir, "ok.sym.vts", "3\n2\n1\n");
  CHECK(read_tosca_5k_pairs(dir + "/ok", 3) ==
        std::vector<std::array<int, 2>>{{0, 2}, {1, 1}, {2, 0}});
  CHECK_THROWS_WITH(read_tosca_5k_pairs(dir + "/ok", 2), Catch::Contains("exceeds the 2 vertices"));
  write_file(dir, "short.vts", "1\n2\n3\n");
  write_file(dir, "short.sym.vts", "3\n2\n");
  CHECK_THROWS_WITH(read_tosca_5k_pairs(dir + "/short"), Catch::Contains("pair line by line"));
  write_file(dir, "zero.vts", "1\n0\n");
  write_file(dir, "zero.sym.vts", "1\n2\n");
  CHECK_THROWS_WITH(read_tosca_5k_pairs(dir + "/zero"), Catch::Contains("zero.vts: line 2"));
  write_file(dir, "junk.vts", "1\n2x\n");
  write_file(dir, "junk.sym.vts", "1\n2\n");
  CHECK_THROWS_AS(read_tosca_5k_pairs(dir + "/junk"), InvalidInput);
  write_file(dir, "two.vts", "1 2\n");
  write_file(dir, "two.sym.vts", "1\n");
  CHECK_THROWS_WITH(read_tosca_5k_pairs(dir + "/two"),
                    Catch::Contains("expected one vertex index"));
  CHECK_THROWS_AS(read_tosca_5k_pairs(dir + "/missing"), IoError);

  // Dense maps: TOSCA lines and KIDS floats; fractional values, counts and ranges are checked.
  CHECK(read_tosca_full_sym(write_file(dir, "a.sym", "2\n1\n3\n"), 3) == std::vector<int>{1, 0, 2});
  CHECK(read_tosca_full_sym(write_file(dir, "k.txt", "   2.0000000e+00   1.0000000e+00\n")) ==
        std::vector<int>{1, 0});
  CHECK_THROWS_WITH(read_tosca_full_sym(write_file(dir, "f.txt", "2.5 1\n")),
                    Catch::Contains("entry 1"));
  CHECK_THROWS_WITH(read_tosca_full_sym(write_file(dir, "n.sym", "2\n1\n"), 3),
                    Catch::Contains("2 entries"));
  CHECK_THROWS_WITH(read_tosca_full_sym(write_file(dir, "r.sym", "2\n3\n")),
                    Catch::Contains("2-entry map"));
  CHECK_THROWS_AS(read_tosca_full_sym(write_file(dir, "e.sym", "\n")), InvalidInput);
  CHECK_THROWS_AS(read_tosca_full_sym(dir + "/missing.sym"), IoError);
}

// ---------------------------------------------------------------------------------------------

TEST_CASE("ground-truth maps score ~100%, the identity scores poorly",
          "[support][eval][score][slow]") {
  struct Case {
    const char* sym;
    const char* mesh;
  };
  for (const Case c : {Case{"meshes/tosca_full/cat.sym", "meshes/tosca_full/cat0.off"},
                       Case{"meshes/tosca_full/michael.sym", "meshes/tosca_full/michael1.off"}}) {
    INFO(c.mesh);
    const SurfaceMesh m = read_mesh(shared_data(c.mesh));
    const std::vector<int> sym = read_tosca_full_sym(shared_data(c.sym), m.num_vertices());
    const auto gt = pairs_from_map(sym);
    // 1000 evenly spaced pairs of the 28k / 53k: a bad map costs one geodesic disc per pair.
    SymmetryScoreOptions o;
    o.max_pairs = 1000;
    const SymmetryMapScore self = score_symmetric_map(m, sym, gt, o);
    CHECK(self.fraction_within == 1.0);
    CHECK(self.mean_error == 0.0);
    CHECK(self.pairs_evaluated == 1000);
    CHECK(self.pairs_total == m.num_vertices());
    const SymmetryMapScore id = score_symmetric_map(m, identity_map(m.num_vertices()), gt, o);
    WARN(c.mesh << ": identity map: within 0.05 " << id.fraction_within << ", mean "
                << id.mean_error << (id.mean_is_estimate ? " (estimate)" : "") << ", median "
                << id.median_error << ", " << id.censored << " censored, " << id.seconds << " s");
    CHECK(id.fraction_within < 0.3);
    CHECK(id.median_error > 0.1);
    CHECK(id.mean_error > 0.15);
    REQUIRE(id.curve_fraction.size() == 25);
    CHECK(std::is_sorted(id.curve_fraction.begin(), id.curve_fraction.end()));
  }
}

TEST_CASE("independent ground truths agree, and an extrinsic mirror map scores well in pose 0",
          "[support][eval][score]") {
  // wolf.sym (TOSCA, dense) against the BCICP sparse pairs of the same vertices.
  const SurfaceMesh wolf = read_mesh(shared_data("meshes/tosca_5k/wolf0.off"));
  const std::vector<int> sym =
      read_tosca_full_sym(shared_data("meshes/tosca_full/wolf.sym"), wolf.num_vertices());
  const auto wolf_gt =
      read_tosca_5k_pairs(shared_data("meshes/tosca_5k/wolf0"), wolf.num_vertices());
  const SymmetryMapScore w = score_symmetric_map(wolf, sym, wolf_gt);
  WARN("wolf.sym vs wolf0 BCICP pairs: within 0.05 "
       << w.fraction_within << ", mean " << w.mean_error << ", median " << w.median_error << ", "
       << w.seconds << " s");
  CHECK(w.fraction_within > 0.97);
  CHECK(w.mean_error < 0.02);

  // A pose-0 shape is close to extrinsically symmetric: the nearest vertex to the mirror
  // image scores well, but not perfectly (so the errors are real geodesics, not zeros).
  for (const char* shape : {"cat0", "david0"}) {
    const std::string base = shared_data(std::string("meshes/tosca_5k/") + shape);
    const SurfaceMesh m = read_mesh(base + ".off");
    const auto gt = read_tosca_5k_pairs(base, m.num_vertices());
    const SymmetryMapScore e = score_symmetric_map(m, extrinsic_mirror_map(m), gt);
    const SymmetryMapScore id = score_symmetric_map(m, identity_map(m.num_vertices()), gt);
    WARN(shape << " extrinsic mirror: within 0.05 " << e.fraction_within << ", mean "
               << e.mean_error << ", median " << e.median_error << ", " << e.seconds
               << " s; identity: within " << id.fraction_within << ", mean " << id.mean_error
               << (id.mean_is_estimate ? " (estimate)" : "") << ", " << id.seconds << " s");
    CHECK(e.fraction_within > 0.9);
    CHECK(e.mean_error > 0.0);
    CHECK(e.mean_error < 0.03);
    CHECK(id.fraction_within < 0.3);
    CHECK(id.mean_error > 5 * e.mean_error);
  }
}

TEST_CASE("the map score: exact small cases, censoring and input checks",
          "[support][eval][score]") {
  const SurfaceMesh m = icosphere(4);
  const double scale = std::sqrt(surface_area(m));
  CHECK(scale == Approx(std::sqrt(4 * kPi)).epsilon(0.01));
  // Map every vertex to the antipode's nearest vertex; the ground truth says "identity", so
  // every error is ≈ π / sqrt(4π) ≈ 0.886, far beyond the exact radius.
  std::vector<int> far(static_cast<std::size_t>(m.num_vertices()));
  for (int i = 0; i < m.num_vertices(); ++i)
    (m.V.rowwise() + m.V.row(i)).rowwise().squaredNorm().minCoeff(&far[i]);
  SymmetryScoreOptions o;
  o.max_censored_exact = 20;
  const SymmetryMapScore s =
      score_symmetric_map(m, far, pairs_from_map(identity_map(m.num_vertices())), o);
  CHECK(s.fraction_within == 0.0);
  CHECK(s.censored == s.pairs_evaluated);
  CHECK(s.mean_is_estimate);
  CHECK(s.mean_error == Approx(kPi / scale).epsilon(0.02));
  CHECK(s.median_is_bound);
  // Half the pairs exact (identity), half far: fraction 0.5, and the mean is exact with no cap.
  auto half = pairs_from_map(identity_map(m.num_vertices()));
  std::vector<int> mixed = identity_map(m.num_vertices());
  for (int i = 0; i < m.num_vertices(); i += 2) mixed[i] = far[i];
  o.max_censored_exact = 0;  // 0 = compute every censored error
  const SymmetryMapScore h = score_symmetric_map(m, mixed, half, o);
  CHECK(h.fraction_within == Approx(0.5).margin(0.01));
  CHECK(!h.mean_is_estimate);
  CHECK(h.mean_error == Approx(0.5 * kPi / scale).epsilon(0.02));

  CHECK_THROWS_AS(score_symmetric_map(m, std::vector<int>(3, 0), half), InvalidInput);
  CHECK_THROWS_AS(score_symmetric_map(m, mixed, {{0, m.num_vertices()}}), InvalidInput);
  CHECK_THROWS_AS(score_symmetric_map(m, mixed, {}), InvalidInput);
  CHECK_THROWS_AS(involution_violation({0, 2}), InvalidInput);
  CHECK(involution_violation({1, 0, 0}) == Approx(1.0 / 3.0));
}

TEST_CASE("geodesic distortion: zero for an isometry, small for a ground truth, large for noise",
          "[support][eval][distortion]") {
  // The reflection z -> -z of an icosphere maps its vertices onto vertices (the subdivision
  // is symmetric), and it is an isometry of the mesh: distortion 0 up to rounding.
  const SurfaceMesh sphere = icosphere(3);
  std::vector<std::array<int, 2>> reflection;
  for (int i = 0; i < sphere.num_vertices(); ++i) {
    Vec3 image = sphere.V.row(i).transpose();
    image.z() = -image.z();
    int j = 0;
    const double gap =
        (sphere.V.rowwise() - image.transpose()).rowwise().squaredNorm().minCoeff(&j);
    REQUIRE(gap < 1e-20);
    reflection.push_back({i, j});
  }
  const GeodesicDistortion iso = geodesic_distortion(sphere, reflection, 60);
  CHECK(iso.landmarks == 60);
  CHECK(iso.unreachable == 0);
  CHECK(iso.mean < 1e-12);
  // The scramble i -> (i * 7919) mod n is no isometry: a random map of the unit sphere gives
  // E|d1 - d2| / sqrt(4 pi) of about 0.19 (measured 0.191 here).
  std::vector<int> scramble(static_cast<std::size_t>(sphere.num_vertices()));
  for (int i = 0; i < sphere.num_vertices(); ++i)
    scramble[i] = static_cast<int>((static_cast<long>(i) * 7919) % sphere.num_vertices());
  const GeodesicDistortion noise = geodesic_distortion(sphere, scramble, reflection, 60);
  CHECK(noise.mean > 0.1);

  // TOSCA david0 (pose 0, isometric): its ground truth preserves geodesics to well under 1% of
  // sqrt(area) (measured 2026-12-24: 0.0028 on 100 of its 5000 pairs), and a map that sends each
  // vertex to one half the index range away does not. The identity is an isometry as well:
  // distortion alone does not say that a map is a symmetry (the score against a ground truth does).
  const std::string base = shared_data("meshes/tosca_5k/david0");
  const SurfaceMesh david = read_mesh(base + ".off");
  const auto gt = read_tosca_5k_pairs(base, david.num_vertices());
  const GeodesicDistortion truth = geodesic_distortion(david, gt);
  WARN("david0 ground truth: distortion " << truth.mean << " on " << truth.landmarks
                                          << " landmarks");
  CHECK(truth.landmarks == 100);
  CHECK(truth.mean > 0.0);
  CHECK(truth.mean < 0.01);
  CHECK(geodesic_distortion(david, identity_map(david.num_vertices()), gt).mean == 0.0);
  std::vector<int> shifted(static_cast<std::size_t>(david.num_vertices()));
  for (int i = 0; i < david.num_vertices(); ++i)
    shifted[i] = (i + david.num_vertices() / 2) % david.num_vertices();
  CHECK(geodesic_distortion(david, shifted, gt).mean > 10 * truth.mean);

  CHECK_THROWS_AS(geodesic_distortion(david, gt, 1), InvalidInput);
  CHECK_THROWS_AS(geodesic_distortion(david, {{0, david.num_vertices()}, {1, 2}}), InvalidInput);
  CHECK_THROWS_AS(geodesic_distortion(david, std::vector<int>(3, 0), gt), InvalidInput);
}

// ---------------------------------------------------------------------------------------------

namespace {

struct PairRatios {
  double length = 0.0, axis_length = 0.0, thickness = 0.0;
};

// Right / left ratios of every pair of a figure, measured on its own mesh.
std::vector<PairRatios> pair_ratios(const Figure& fig) {
  const LimbSampling sampling = sample_limbs(fig);
  const std::vector<LimbMeasure> m = measure_limbs(sampling, fig.mesh);
  auto find = [&](int id) {
    return *std::find_if(m.begin(), m.end(),
                         [id](const LimbMeasure& x) { return x.limb_id == id; });
  };
  std::vector<PairRatios> out;
  for (const auto& pr : fig.pairs) {
    const LimbMeasure l = find(pr[0]), r = find(pr[1]);
    out.push_back(
        {r.geodesic_length / l.geodesic_length, r.length / l.length, r.thickness / l.thickness});
  }
  return out;
}

FigureOptions asym(FigureOptions o, double length, double thickness) {
  o.length_asymmetry = length;
  o.thickness_asymmetry = thickness;
  return o;
}

}  // namespace

TEST_CASE("limb ratios recover the generated asymmetry", "[support][eval][limbs]") {
  struct Case {
    double length_asym, thickness_asym;
    double length_ratio, thickness_ratio, tolerance;
  };
  // Measured over seeds 1-10 (docs/symmetry_eval.md), pose 30°: length ratio 1.186-1.220 for
  // 1.2 and 0.989-1.013 for 1.0 (0.990-1.032 when only the thickness differs: a thicker
  // tube moves the rings' joint clearance), thickness ratio 1.198-1.213 / 0.994-1.010.
  for (const Case c : {Case{0.0, 0.2, 1.0, 1.2, 0.04}, Case{0.2, 0.0, 1.2, 1.0, 0.03},
                       Case{0.0, 0.0, 1.0, 1.0, 0.02}})
    for (const bool quad : {false, true})
      for (std::uint32_t seed = 1; seed <= 5; ++seed) {
        const Figure fig = make_figure(asym(quad ? quadruped_preset(seed) : human_preset(seed),
                                            c.length_asym, c.thickness_asym));
        INFO((quad ? "quadruped" : "human") << " seed " << seed << ", asymmetry length "
                                            << c.length_asym << " thickness " << c.thickness_asym);
        const std::vector<PairRatios> ratios = pair_ratios(fig);
        REQUIRE(ratios.size() == 2);
        for (const PairRatios& r : ratios) {
          CHECK(r.axis_length == Approx(c.length_ratio).epsilon(c.tolerance));
          CHECK(r.thickness ==
                Approx(c.thickness_ratio).epsilon(c.thickness_asym > 0 ? 0.03 : 0.02));
        }
      }
}

TEST_CASE("limb measures match the model, on the input and after a similarity",
          "[support][eval][limbs]") {
  const Figure fig = make_figure(quadruped_preset(4));
  const LimbSampling sampling = sample_limbs(fig);
  REQUIRE(sampling.limbs.size() == fig.limbs.size());
  const std::vector<LimbMeasure> m = measure_limbs(sampling, fig.mesh);
  for (std::size_t k = 0; k < m.size(); ++k) {
    const LimbSample& ls = sampling.limbs[k];
    INFO("limb " << ls.limb_id);
    CHECK(ls.limb_id == fig.limbs[k].id);
    CHECK(!ls.root.empty());
    CHECK(ls.vertices.size() > 300);
    // The tip vertex is at the apex of the round end.
    CHECK((fig.mesh.V.row(ls.tip).transpose() - fig.limbs[k].tip).norm() ==
          Approx(fig.limbs[k].radius_tip).epsilon(0.15));
    if (fig.limbs[k].pair < 0) continue;  // head and tail are short; no ratio is taken of them
    CHECK(m[k].length == Approx(ls.visible_length).epsilon(0.03));
    CHECK(m[k].thickness == Approx(ls.expected_thickness).epsilon(0.03));
    CHECK(m[k].rings_used >= 3);
    CHECK(m[k].geodesic_length < ls.expected_geodesic_length);  // cuts the inside of the bends
    CHECK(m[k].geodesic_length > 0.75 * ls.expected_geodesic_length);
  }
  // Nothing depends on where the mesh is or how it is turned; lengths scale with it.
  SurfaceMesh moved = fig.mesh;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  moved.V = ((2.0 * fig.mesh.V * R.transpose()).rowwise() + Eigen::RowVector3d(5, -1, 2)).eval();
  const std::vector<LimbMeasure> m2 = measure_limbs(sampling, moved);
  for (std::size_t k = 0; k < m.size(); ++k) {
    CHECK(m2[k].length == Approx(2.0 * m[k].length).epsilon(1e-9));
    CHECK(m2[k].thickness == Approx(2.0 * m[k].thickness).epsilon(1e-9));
    CHECK(m2[k].geodesic_length == Approx(2.0 * m[k].geodesic_length).epsilon(1e-9));
  }
  SurfaceMesh other = fig.mesh;
  other.V.conservativeResize(other.V.rows() - 1, 3);
  CHECK_THROWS_AS(measure_limbs(sampling, other), InvalidInput);
}

TEST_CASE("in the rest pose the geodesic limb length also gives the ratio",
          "[support][eval][limbs]") {
  // Posed limbs make the geodesic cut corners differently on each side (ratios 1.10-1.31 for
  // 1.2 at 30°); in the rest pose both sides have the same shape.
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    FigureOptions o = asym(human_preset(seed), 0.2, 0.0);
    o.pose_angle_deg = 0.0;
    INFO("seed " << seed);
    for (const PairRatios& r : pair_ratios(make_figure(o))) {
      CHECK(r.length == Approx(1.2).epsilon(0.05));  // measured 1.207-1.251 over seeds 1-10
      CHECK(r.axis_length == Approx(1.2).epsilon(0.02));
    }
  }
}

// ---------------------------------------------------------------------------------------------

TEST_CASE("face checks: identity, reversed faces, a fold, a collapse", "[support][eval][faces]") {
  const Figure fig = make_figure(human_preset(2));
  const SurfaceMesh& m = fig.mesh;
  const DeformationCheck same = compare_faces(m, m);
  CHECK(same.faces == m.num_faces());
  CHECK(same.flipped == 0);
  CHECK(same.new_degenerate == 0);
  CHECK(same.degenerate ==
        same.degenerate_before);  // marching tetrahedra leaves a few slivers < 0.1°
  CHECK(same.degenerate < m.num_faces() / 500);
  CHECK(same.min_normal_dot == Approx(1.0));
  CHECK(same.closed_manifold);

  SurfaceMesh reversed = m;
  reversed.F.col(1).swap(reversed.F.col(2));
  CHECK(compare_faces(m, reversed).flipped == m.num_faces() - same.degenerate);

  // Fold: mirror every vertex above the plane z = cut into the space below it. A mirrored
  // face with unit normal n gets normal -n + 2 n_z e_z, so dot = 2 n_z² - 1: exactly the faces
  // above the plane whose normal is more than 45° from vertical turn over.
  const double cut = 0.6;
  SurfaceMesh folded = m;
  for (int v = 0; v < folded.num_vertices(); ++v)
    if (folded.V(v, 2) > cut) folded.V(v, 2) = 2 * cut - folded.V(v, 2);
  int expected = 0, straddling = 0;
  for (int f = 0; f < m.num_faces(); ++f) {
    int above = 0;
    for (int c = 0; c < 3; ++c) above += m.V(m.F(f, c), 2) > cut;
    const Vec3 p0 = m.V.row(m.F(f, 0)).transpose();
    const Vec3 n = (m.V.row(m.F(f, 1)).transpose() - p0)
                       .cross(m.V.row(m.F(f, 2)).transpose() - p0)
                       .normalized();
    expected += above == 3 && 2 * n.z() * n.z() - 1 < 0;
    straddling += above == 1 || above == 2;
  }
  const DeformationCheck fold = compare_faces(m, folded);
  WARN("fold: " << fold.flipped << " flipped; " << expected << " expected, " << straddling
                << " faces straddle the plane");
  CHECK(expected > 1000);
  CHECK(fold.flipped >= expected - same.degenerate);
  CHECK(fold.flipped <= expected + straddling);
  CHECK(fold.min_normal_dot < -0.9);
  CHECK(fold.closed_manifold);  // moving vertices keeps the topology

  // Collapse: one corner moved onto the midpoint of the opposite edge.
  SurfaceMesh flat = m;
  flat.V.row(flat.F(0, 2)) = 0.5 * (flat.V.row(flat.F(0, 0)) + flat.V.row(flat.F(0, 1)));
  const DeformationCheck col = compare_faces(m, flat);
  CHECK(col.new_degenerate >= 1);

  // Sizes must agree; an open "after" is reported.
  SurfaceMesh open = m;
  open.F.conservativeResize(open.F.rows() - 1, 3);
  CHECK_THROWS_AS(compare_faces(m, open), InvalidInput);
  CHECK(!compare_faces(open, open).closed_manifold);
}

// Right / left ratios of every pair and measured / model values of every paired limb, over the
// presets; a hidden test that prints the numbers quoted in docs/symmetry_eval.md.
TEST_CASE("limb measures stats", "[.symmetry-eval-stats]") {
  for (const double pose : {30.0, 0.0})
    for (const bool quad : {false, true})
      for (std::uint32_t seed = 1; seed <= 10; ++seed)
        for (const auto& [la, ta] :
             std::vector<std::pair<double, double>>{{0.0, 0.0}, {0.2, 0.0}, {0.0, 0.2}}) {
          FigureOptions o = asym(quad ? quadruped_preset(seed) : human_preset(seed), la, ta);
          o.pose_angle_deg = pose;
          const Figure fig = make_figure(o);
          const LimbSampling sampling = sample_limbs(fig);
          const std::vector<LimbMeasure> m = measure_limbs(sampling, fig.mesh);
          std::ostringstream line;
          line << "pose " << pose << (quad ? " quad" : " human") << " seed " << seed << " la " << la
               << " ta " << ta << ":";
          for (const auto& r : pair_ratios(fig))
            line << "  geo " << r.length << " len " << r.axis_length << " thick " << r.thickness;
          for (std::size_t k = 0; k < m.size(); ++k)
            if (fig.limbs[k].pair >= 0)
              line << "\n   limb " << m[k].limb_id << " geo/model "
                   << m[k].geodesic_length / sampling.limbs[k].expected_geodesic_length
                   << " len/model " << m[k].length / sampling.limbs[k].visible_length
                   << " thick/model " << m[k].thickness / sampling.limbs[k].expected_thickness
                   << " rings " << m[k].length_rings << "/" << m[k].rings_used;
          std::cout << line.str() << "\n";
        }
}
