// CGAL's per-facet SDF machinery (internal SDF_calculation: the same code `sdf_values` runs,
// but over a face range of our choosing). Kept in its own TU: it pulls in the AABB tree.
#include "skelsym/mesh/shape_diameter.h"

#include "../detail/cgal_hidden_begin.h"
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_segmentation/internal/SDF_calculation.h>
#include "../detail/cgal_hidden_end.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Geometry>

#include "../detail/parallel.h"
#include "../detail/shape_diameter_with.h"
#include "../detail/triangle_bvh.h"
#include "skelsym/core/exceptions.h"

namespace skelsym {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Vpm = Mesh::Property_map<Mesh::Vertex_index, Point>;
using SdfCalc = CGAL::internal::SDF_calculation<Mesh, Vpm, Kernel>;
using detail::TriangleBvh;

// CGAL's robust mean of one face's accepted ray lengths (SDF_calculation's
// remove_outliers_and_calculate_sdf_value, with the unit weights of its default sampler): the
// median m and the median absolute deviation d (each the mean of the two middle values for an
// even count), then the mean of the lengths within 1.5 d of m, or m if none is.
double robust_mean(std::vector<double>& len, std::vector<double>& dev) {
  const std::size_t n = len.size();
  if (n == 1) return len[0];
  const std::size_t half = n / 2;
  auto median = [&](std::vector<double>& x) {
    std::nth_element(x.begin(), x.begin() + static_cast<long>(half), x.end());
    double m = x[half];
    if (n % 2 == 0)
      m = 0.5 * (m + *std::max_element(x.begin(), x.begin() + static_cast<long>(half)));
    return m;
  };
  const double m = median(len);
  dev.resize(n);
  for (std::size_t i = 0; i < n; ++i) dev[i] = std::abs(len[i] - m);
  const double d = median(dev);
  double sum = 0.0, count = 0.0;
  for (const double l : len)
    if (!(std::abs(l - m) > 1.5 * d)) sum += l, count += 1.0;
  return sum == 0.0 ? m : sum / count;
}

// One face's SDF with the library's own ray caster: CGAL's rays (the cone about the inward
// normal, its disk sampled by Vogel's method, the disk's axes those of CGAL's Plane_3 base
// vectors), each kept if its first hit is a face it leaves the shape through.
double face_sdf(const MatX3d& V, const MatX3i& F, const TriangleBvh& bvh, int f,
                const std::vector<std::array<double, 2>>& disk, double cone_angle,
                std::vector<double>& len, std::vector<double>& dev) {
  const Vec3 p1 = V.row(F(f, 0)).transpose(), p2 = V.row(F(f, 1)).transpose(),
             p3 = V.row(F(f, 2)).transpose();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Vec3 n = (p1 - p2).cross(p3 - p2);  // inward for a counter-clockwise face
  if (n.squaredNorm() == 0.0) return nan;
  n /= std::sqrt(n.squaredNorm());
  if (!n.allFinite()) return nan;
  const Vec3 centre = (p1 + p2 + p3) / 3.0;
  // Plane_3::base1(): drop the normal's smallest coordinate (an axis where one is zero).
  Vec3 v1;
  if (n.x() == 0.0)
    v1 = Vec3::UnitX();
  else if (n.y() == 0.0)
    v1 = Vec3::UnitY();
  else if (n.z() == 0.0)
    v1 = Vec3::UnitZ();
  else {
    const double a = std::abs(n.x()), b = std::abs(n.y()), c = std::abs(n.z());
    if (a <= b && a <= c)
      v1 = Vec3(0.0, -n.z(), n.y());
    else if (b <= a && b <= c)
      v1 = Vec3(-n.z(), 0.0, n.x());
    else
      v1 = Vec3(-n.y(), n.x(), 0.0);
  }
  Vec3 v2 = n.cross(v1);
  v1 /= std::sqrt(v1.squaredNorm()), v2 /= std::sqrt(v2.squaredNorm());
  const Vec3 axis = n * std::cos(cone_angle / 2.0);
  const double spread = std::sin(cone_angle / 2.0);
  len.clear();
  for (const auto& [x, y] : disk) {
    const Vec3 dir = axis + (v1 * (spread * x) + v2 * (spread * y));
    const TriangleBvh::Hit hit = bvh.first_hit(centre, dir, f);
    if (hit.face < 0) continue;
    const Vec3 q1 = V.row(F(hit.face, 0)).transpose(), q2 = V.row(F(hit.face, 1)).transpose(),
               q3 = V.row(F(hit.face, 2)).transpose();
    if (!(dir.dot((q2 - q1).cross(q3 - q1)) > 0.0))
      continue;  // entered the surface there: not a diameter
    len.push_back(hit.t * std::sqrt(dir.squaredNorm()));
  }
  return len.empty() ? nan : robust_mean(len, dev);
}

void check_faces(const SurfaceMesh& mesh, const std::vector<int>& faces) {
  for (const int f : faces)
    if (f < 0 || f >= mesh.num_faces())
      throw InvalidInput("shape_diameter: face id " + std::to_string(f) + " out of range");
}

Eigen::VectorXd bvh_shape_diameter(const SurfaceMesh& mesh, const std::vector<int>& faces,
                                   const SdfOptions& options, const TriangleBvh& bvh) {
  // Vogel's disk with CGAL's default bias to the centre: radius i/n, angle i·(3 − √5)·π.
  const int n = std::max(1, options.rays);
  std::vector<std::array<double, 2>> disk(static_cast<std::size_t>(n));
  const double golden = 3.0 - std::sqrt(5.0);
  for (int i = 0; i < n; ++i) {
    const double q = i * golden * CGAL_PI, r = static_cast<double>(i) / n;
    disk[static_cast<std::size_t>(i)] = {r * std::cos(q), r * std::sin(q)};
  }
  const double cone = std::clamp(options.cone_angle_deg * CGAL_PI / 180.0, 0.0, CGAL_PI);
  Eigen::VectorXd out(static_cast<Eigen::Index>(faces.size()));
  detail::parallel_chunks(
      faces.size(), 32, options.threads, [&](std::size_t begin, std::size_t end) {
        std::vector<double> len, dev;
        for (std::size_t k = begin; k < end; ++k) {
          const double v = face_sdf(mesh.V, mesh.F, bvh, faces[k], disk, cone, len, dev);
          out(static_cast<Eigen::Index>(k)) =
              v > 0.0 && std::isfinite(v) ? v : std::numeric_limits<double>::quiet_NaN();
        }
      });
  return out;
}

}  // namespace

Eigen::VectorXd shape_diameter(const SurfaceMesh& mesh, const std::vector<int>& faces,
                               const SdfOptions& options) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(faces.size()));
  if (faces.empty()) return out;
  check_faces(mesh, faces);
  if (options.ray_caster == SdfRayCaster::Bvh)
    return bvh_shape_diameter(mesh, faces, options, TriangleBvh(mesh.V, mesh.F));

  // A plain face-vertex structure is enough for ray casting, and unlike add_face() it
  // accepts non-manifold input, which SDF does not mind.
  Mesh cm;
  // Room for everything first: grown one element at a time, the property arrays reallocated
  // and page-faulted their way up (a third of a 20k-face mesh's set-up time, perf).
  cm.reserve(static_cast<Mesh::size_type>(mesh.num_vertices()),
             static_cast<Mesh::size_type>(3 * mesh.num_faces() / 2 + 3),
             static_cast<Mesh::size_type>(mesh.num_faces()));
  for (int i = 0; i < mesh.num_vertices(); ++i) cm.add_vertex(Point(mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2)));
  std::vector<Mesh::Face_index> handle(static_cast<std::size_t>(mesh.num_faces()));
  for (int f = 0; f < mesh.num_faces(); ++f)
    handle[static_cast<std::size_t>(f)] =
        cm.add_face(Mesh::Vertex_index(mesh.F(f, 0)), Mesh::Vertex_index(mesh.F(f, 1)),
                    Mesh::Vertex_index(mesh.F(f, 2)));

  std::vector<Mesh::Face_index> query;
  std::vector<Eigen::Index> slot;
  for (std::size_t k = 0; k < faces.size(); ++k) {
    out(static_cast<Eigen::Index>(k)) = std::numeric_limits<double>::quiet_NaN();
    const auto h = handle[static_cast<std::size_t>(faces[k])];
    if (h != Mesh::null_face()) {
      query.push_back(h);
      slot.push_back(static_cast<Eigen::Index>(k));
    }
  }
  auto values = cm.add_property_map<Mesh::Face_index, double>("f:sdf", -1.0).first;
  // Rays (use_diagonal = false) rather than CGAL's default segments as long as the bounding-box
  // diagonal: a segment lists every face it crosses and keeps the nearest, a ray stops at the
  // first hit (AABB_tree::first_intersection). Same hits (measured: SDF within 3e-14 relative
  // on camel, man and armadillo x4); 25-30% less time per ray.
  const SdfCalc calc(cm, cm.points(), /*build_kd_tree=*/false, /*use_diagonal=*/false);
  // The tree is built above and only read by the queries, and each face writes its own
  // value: chunks of faces can be cast on several threads.
  detail::parallel_chunks(query.size(), 32, options.threads, [&](std::size_t begin, std::size_t end) {
    calc.calculate_sdf_values(query.begin() + static_cast<std::ptrdiff_t>(begin),
                              query.begin() + static_cast<std::ptrdiff_t>(end),
                              options.cone_angle_deg * CGAL_PI / 180.0,
                              static_cast<std::size_t>(std::max(1, options.rays)), values);
  });
  for (std::size_t k = 0; k < query.size(); ++k) {
    const double v = values[query[k]];
    if (v > 0.0 && std::isfinite(v)) out(slot[k]) = v;
  }
  return out;
}

Eigen::VectorXd detail::shape_diameter_with(const TriangleBvh& bvh, const SurfaceMesh& mesh,
                                            const std::vector<int>& faces,
                                            const SdfOptions& options) {
  check_faces(mesh, faces);
  if (faces.empty()) return Eigen::VectorXd(0);
  return bvh_shape_diameter(mesh, faces, options, bvh);
}

}  // namespace skelsym
