// The shape diameter's own ray caster against CGAL's, on real meshes: the same rays and the
// same formula, so the values must agree face by face, not just on average.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "skelsym/core/exceptions.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/mesh/shape_diameter.h"
#include "support/data_paths.h"

using namespace skelsym;
using skelsym::test::shared_data;

TEST_CASE("the SDF's own ray caster gives CGAL's values face by face", "[sdf][real]") {
  // Thin limbs (camel's legs, the man's fingers), a bumpy scan (armadillo), a quad mesh
  // triangulated (horse_quad), and a mesh with genus (fertility).
  const std::vector<std::string> files = {
      "meshes/cgal/camel.off", "meshes/cgal/man.off", "meshes/cgal/armadillo.off",
      "meshes/libigl/horse_quad.obj", "meshes/libigl/fertility.off"};
  for (const std::string& file : files) {
    INFO(file);
    const SurfaceMesh mesh = read_mesh(shared_data(file));
    std::vector<int> faces;
    const int step = std::max(1, mesh.num_faces() / 1500);
    for (int f = 0; f < mesh.num_faces(); f += step) faces.push_back(f);
    SdfOptions own, cgal;
    cgal.ray_caster = SdfRayCaster::CgalAabb;
    const Eigen::VectorXd a = shape_diameter(mesh, faces, own);
    const Eigen::VectorXd b = shape_diameter(mesh, faces, cgal);
    REQUIRE(a.size() == b.size());
    // A ray through an edge or a vertex may be said to hit either face there (the same point,
    // but perhaps another verdict on whether it leaves the shape): a few faces may differ.
    int agree = 0, finite = 0;
    for (Eigen::Index k = 0; k < a.size(); ++k) {
      if (std::isfinite(b(k))) ++finite;
      if (std::isnan(a(k)) && std::isnan(b(k)))
        ++agree;
      else if (std::isfinite(a(k)) && std::isfinite(b(k)) && std::abs(a(k) - b(k)) <= 1e-9 * b(k))
        ++agree;
    }
    CHECK(finite >= 0.95 * static_cast<double>(a.size()));  // the comparison is not of empty values
    CHECK(agree >= 0.995 * static_cast<double>(a.size()));
  }
}

TEST_CASE("SDF of a capped cylinder is its diameter, with either ray caster", "[sdf]") {
  // A closed cylinder of radius 1, length 10, 64 segments: away from the caps, the inward
  // rays cross the diameter (the cone's spread adds a few percent at most).
  SurfaceMesh m;
  const int seg = 64, rings = 41;
  m.V.resize(seg * rings + 2, 3);
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < seg; ++s) {
      const double t = 2.0 * M_PI * s / seg;
      m.V.row(r * seg + s) << std::cos(t), std::sin(t), 10.0 * r / (rings - 1);
    }
  m.V.row(seg * rings) << 0, 0, 0;
  m.V.row(seg * rings + 1) << 0, 0, 10;
  std::vector<std::array<int, 3>> F;
  for (int r = 0; r + 1 < rings; ++r)
    for (int s = 0; s < seg; ++s) {
      const int a = r * seg + s, b = r * seg + (s + 1) % seg, c = a + seg, d = b + seg;
      F.push_back({a, b, d});
      F.push_back({a, d, c});
    }
  for (int s = 0; s < seg; ++s) {
    F.push_back({seg * rings, (s + 1) % seg, s});
    F.push_back({seg * rings + 1, (rings - 1) * seg + s, (rings - 1) * seg + (s + 1) % seg});
  }
  m.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t f = 0; f < F.size(); ++f)
    m.F.row(static_cast<Eigen::Index>(f)) << F[f][0], F[f][1], F[f][2];
  std::vector<int> middle;
  for (int s = 0; s < 2 * seg; ++s) middle.push_back(20 * 2 * seg + s);
  SdfOptions cgal;
  cgal.ray_caster = SdfRayCaster::CgalAabb;
  const Eigen::VectorXd own = shape_diameter(m, middle), ref = shape_diameter(m, middle, cgal);
  for (Eigen::Index k = 0; k < own.size(); ++k) {
    CHECK(own(k) == Approx(2.0).epsilon(0.05));
    CHECK(own(k) == Approx(ref(k)).epsilon(1e-9));
  }
  CHECK_THROWS_AS(shape_diameter(m, {static_cast<int>(F.size())}), InvalidInput);
  // Seen from outside (faces reversed), every ray enters the surface where it hits: no value.
  SurfaceMesh flipped = m;
  flipped.F.col(1).swap(flipped.F.col(2));
  const Eigen::VectorXd out = shape_diameter(flipped, middle);
  for (Eigen::Index k = 0; k < out.size(); ++k) CHECK(std::isnan(out(k)));
}

TEST_CASE("SDF with a non-finite vertex: no value there, the rest unchanged", "[sdf]") {
  // The library's callers reject NaN meshes first; the ray caster itself must not be poisoned.
  SurfaceMesh m = read_mesh(shared_data("meshes/cgal/homer.off"));
  std::vector<int> faces;
  for (int f = 0; f < m.num_faces(); f += 50) faces.push_back(f);
  const Eigen::VectorXd before = shape_diameter(m, faces);
  const int bad = m.F(faces[3], 0);
  m.V(bad, 1) = std::numeric_limits<double>::quiet_NaN();
  const Eigen::VectorXd after = shape_diameter(m, faces);
  CHECK(std::isnan(after(3)));
  int same = 0;
  for (Eigen::Index k = 0; k < after.size(); ++k)
    if (std::isfinite(after(k)) && std::abs(after(k) - before(k)) <= 1e-9 * before(k)) ++same;
  CHECK(same >= static_cast<int>(after.size()) - 3);  // rays that hit the lost faces may differ
}
