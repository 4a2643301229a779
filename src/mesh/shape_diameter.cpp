// CGAL's per-facet SDF machinery (internal SDF_calculation: the same code `sdf_values` runs,
// but over a face range of our choosing). Kept in its own TU: it pulls in the AABB tree.
#include "skelsym/mesh/shape_diameter.h"

#include "../detail/cgal_hidden_begin.h"
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_segmentation/internal/SDF_calculation.h>
#include "../detail/cgal_hidden_end.h"

#include <cmath>
#include <limits>
#include <string>

#include "skelsym/core/exceptions.h"
#include "../detail/parallel.h"

namespace skelsym {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Vpm = Mesh::Property_map<Mesh::Vertex_index, Point>;
using SdfCalc = CGAL::internal::SDF_calculation<Mesh, Vpm, Kernel>;

}  // namespace

Eigen::VectorXd shape_diameter(const SurfaceMesh& mesh, const std::vector<int>& faces,
                               const SdfOptions& options) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(faces.size()));
  if (faces.empty()) return out;
  for (const int f : faces)
    if (f < 0 || f >= mesh.num_faces())
      throw InvalidInput("shape_diameter: face id " + std::to_string(f) + " out of range");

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

}  // namespace skelsym
