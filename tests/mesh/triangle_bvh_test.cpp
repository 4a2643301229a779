// The ray-casting tree's refit (private: src/detail/triangle_bvh.h): a tree moved onto a
// deformed copy of the mesh must find the same first hits as a tree built on that copy, since
// the symmetrization's report measures its output with the input's tree, refitted.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "../../src/detail/triangle_bvh.h"
#include "skelsym/io/mesh_io.h"
#include "support/data_paths.h"

using namespace skelsym;
using skelsym::test::shared_data;

namespace {

// Rays from every 7th face centre into the shape and out of it, and along a few fixed
// directions: most hit a face, some leave the mesh.
struct Ray {
  Vec3 o, d;
  int skip;
};

std::vector<Ray> rays_of(const SurfaceMesh& m) {
  std::vector<Ray> out;
  for (int f = 0; f < m.num_faces(); f += 7) {
    const Vec3 a = m.V.row(m.F(f, 0)).transpose(), b = m.V.row(m.F(f, 1)).transpose(),
               c = m.V.row(m.F(f, 2)).transpose();
    const Vec3 n = (b - a).cross(c - a), centre = (a + b + c) / 3.0;
    out.push_back({centre, -n, f});
    out.push_back({centre, n, f});
    out.push_back({centre, Vec3(0.3, -0.5, 0.8) - 0.2 * n.normalized(), f});
  }
  return out;
}

// A smooth bend and stretch, a few percent of the size, as a deformation would make.
MatX3d deformed(const MatX3d& V) {
  const Vec3 lo = V.colwise().minCoeff().transpose(), hi = V.colwise().maxCoeff().transpose();
  const double size = (hi - lo).norm();
  MatX3d out = V;
  for (int i = 0; i < V.rows(); ++i) {
    const double t = (V(i, 0) - lo.x()) / (hi.x() - lo.x());
    out(i, 1) += 0.05 * size * std::sin(3.0 * t);
    out(i, 2) *= 1.0 + 0.1 * t;
  }
  return out;
}

void check_same_hits(const detail::TriangleBvh& a, const detail::TriangleBvh& b,
                     const std::vector<Ray>& rays, int* hits) {
  int differ = 0;
  for (const Ray& r : rays) {
    const auto x = a.first_hit(r.o, r.d, r.skip), y = b.first_hit(r.o, r.d, r.skip);
    differ += x.face != y.face || x.t != y.t;
    *hits += x.face >= 0;
  }
  CHECK(differ == 0);
}

}  // namespace

TEST_CASE("a refitted ray-casting tree finds a new tree's hits on a deformed mesh", "[sdf][bvh]") {
  for (const char* file : {"meshes/cgal/camel.off", "meshes/tosca_5k/cat0.off"}) {
    INFO(file);
    SurfaceMesh m = read_mesh(shared_data(file));
    const MatX3d V0 = m.V;
    detail::TriangleBvh tree(m.V, m.F);
    m.V = deformed(V0);
    const std::vector<Ray> rays = rays_of(m);
    REQUIRE(tree.refit(m.V, m.F));
    int hits = 0;
    check_same_hits(tree, detail::TriangleBvh(m.V, m.F), rays, &hits);
    CHECK(hits > static_cast<int>(rays.size()) / 2);  // the rays do test something
    // And back onto the input: the hits of the input's own tree.
    REQUIRE(tree.refit(V0, m.F));
    hits = 0;
    check_same_hits(tree, detail::TriangleBvh(V0, m.F), rays_of(read_mesh(shared_data(file))),
                    &hits);
  }
}

TEST_CASE("a ray-casting tree is not refitted onto a mesh whose usable faces differ",
          "[sdf][bvh]") {
  SurfaceMesh m = read_mesh(shared_data("meshes/cgal/camel.off"));
  detail::TriangleBvh tree(m.V, m.F);
  const std::vector<Ray> rays = rays_of(m);
  MatX3d collapsed = m.V;
  collapsed.row(m.F(10, 1)) = collapsed.row(m.F(10, 0));  // face 10 (and its neighbours) degenerate
  CHECK_FALSE(tree.refit(collapsed, m.F));
  MatX3d bad = m.V;
  bad(m.F(20, 2), 0) = std::nan("");
  CHECK_FALSE(tree.refit(bad, m.F));
  // Left as it was: still the input's tree.
  int hits = 0;
  check_same_hits(tree, detail::TriangleBvh(m.V, m.F), rays, &hits);
}
