// The one translation unit that instantiates CGAL's MCF skeletonizer (≈ 20 s to compile):
// everything else sees only skelsym types.
#include "skelsym/skeleton/mcf_skeleton.h"

// Before any CGAL header: makes the skeletonizer's internal polyhedron address-ordered.
#include "detail/ordered_arena.h"

#include "../detail/cgal_hidden_begin.h"
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Mean_curvature_flow_skeletonization.h>
#include <CGAL/Surface_mesh.h>
#include "../detail/cgal_hidden_end.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "skelsym/core/exceptions.h"
#include "skelsym/core/stopwatch.h"
#include "skelsym/mesh/mesh_check.h"

namespace skelsym {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Skeletonizer = CGAL::Mean_curvature_flow_skeletonization<Mesh>;
using CgalSkeleton = Skeletonizer::Skeleton;

Mesh to_cgal(const SurfaceMesh& m) {
  Mesh out;
  out.reserve(static_cast<Mesh::size_type>(m.num_vertices()),
              static_cast<Mesh::size_type>(3 * m.num_faces() / 2),
              static_cast<Mesh::size_type>(m.num_faces()));
  for (int i = 0; i < m.num_vertices(); ++i) out.add_vertex(Point(m.V(i, 0), m.V(i, 1), m.V(i, 2)));
  for (int f = 0; f < m.num_faces(); ++f) {
    const auto fd = out.add_face(Mesh::Vertex_index(m.F(f, 0)), Mesh::Vertex_index(m.F(f, 1)),
                                 Mesh::Vertex_index(m.F(f, 2)));
    // add_face refuses non-manifold faces silently (PITFALLS): a refusal means the caller's
    // check was bypassed, and the skeleton would be wrong.
    if (fd == Mesh::null_face())
      throw InvalidInput("face " + std::to_string(f) +
                         " cannot be added to a manifold mesh (non-manifold or misoriented)");
  }
  return out;
}

// One contraction run. Everything CGAL allocates for its polyhedron goes to the current
// OrderedArena, so it must all be destroyed before this function returns.
void contract(const Mesh& cm, double diagonal, const McfOptions& options, McfResult& result) {
  Skeletonizer mcf(cm);
  mcf.set_quality_speed_tradeoff(options.w_H);
  mcf.set_medially_centered_speed_tradeoff(options.w_M);
  mcf.set_is_medially_centered(options.medially_centered);
  mcf.set_max_triangle_angle(options.max_triangle_angle_deg * CGAL_PI / 180.0);
  mcf.set_min_edge_length(options.min_edge_length * diagonal);
  mcf.set_max_iterations(static_cast<std::size_t>(std::max(1, options.max_iterations)));
  mcf.set_area_variation_factor(options.area_variation_factor);

  // The loop of contract_until_convergence(), run here so that iterations are counted and
  // progress can be reported; the stopping rule is CGAL's.
  const double original_area = CGAL::Polygon_mesh_processing::area(cm);
  double last_area = 0.0;
  report_progress(options.progress, "skeleton", 0.0);
  while (true) {
    mcf.contract();
    ++result.iterations;
    const double area = CGAL::Polygon_mesh_processing::area(mcf.meso_skeleton());
    if (std::abs(last_area - area) / original_area < options.area_variation_factor) {
      result.converged = true;
      break;
    }
    last_area = area;
    if (result.iterations >= options.max_iterations) break;
    report_progress(options.progress, "skeleton",
                    static_cast<double>(result.iterations) / options.max_iterations);
  }

  CgalSkeleton skel;
  mcf.convert_to_skeleton(skel);

  const auto n = static_cast<int>(boost::num_vertices(skel));
  SkeletonGraph& g = result.skeleton;
  g.dimension = 3;
  g.positions.resize(n, 3);
  g.samples.assign(static_cast<std::size_t>(n), {});
  for (int i = 0; i < n; ++i) {
    const auto& node = skel[static_cast<std::size_t>(i)];
    g.positions.row(i) << node.point.x(), node.point.y(), node.point.z();
    auto& s = g.samples[static_cast<std::size_t>(i)];
    s.reserve(node.vertices.size());
    for (const auto v : node.vertices) s.push_back(static_cast<int>(v.idx()));
    std::sort(s.begin(), s.end());
  }
  for (const auto e : CGAL::make_range(boost::edges(skel))) {
    int a = static_cast<int>(boost::source(e, skel));
    int b = static_cast<int>(boost::target(e, skel));
    if (a == b) continue;
    if (a > b) std::swap(a, b);
    g.edges.push_back({a, b});
  }
  std::sort(g.edges.begin(), g.edges.end());
  g.edges.erase(std::unique(g.edges.begin(), g.edges.end()), g.edges.end());
}

}  // namespace

McfResult mcf_skeleton(const SurfaceMesh& mesh, const McfOptions& options) {
  Stopwatch clock;
  if (mesh.num_faces() == 0) throw InvalidInput("skeleton extraction needs a non-empty mesh");
  const MeshCheck check = check_mesh(mesh);
  if (!check.closed || !check.manifold)
    throw InvalidInput("skeleton extraction needs a closed manifold mesh (" +
                       std::to_string(check.boundary_edges) + " boundary edges, " +
                       std::to_string(check.non_manifold_edges) + " non-manifold edges, " +
                       std::to_string(check.non_manifold_vertices) +
                       " non-manifold vertices); repair it first");

  const Mesh cm = to_cgal(mesh);
  const double diagonal = bounding_box_diagonal(mesh.V);

  McfResult result;
  // Reserved address space (committed lazily); enlarged and rerun if a contraction needs more.
  std::size_t capacity = (std::size_t{512} << 20) +
                         std::size_t{8192} * static_cast<std::size_t>(mesh.num_faces());
  for (int attempt = 0;; ++attempt) {
    try {
      result = McfResult{};
      detail::OrderedArena arena(capacity);
      detail::ArenaScope scope(arena);
      contract(cm, diagonal, options, result);
      break;
    } catch (const detail::ArenaExhausted&) {
      if (attempt >= 3) throw SolverError("skeletonization needs more memory than it reserved");
      capacity *= 4;
    } catch (const Error&) {
      throw;
    } catch (const std::bad_alloc&) {
      throw;
    } catch (const std::exception& e) {
      throw SolverError(std::string("mean curvature flow skeletonization failed: ") + e.what());
    }
  }

  // Radius: mean distance from a node to the surface vertices it stands for.
  SkeletonGraph& g = result.skeleton;
  g.radius.resize(g.num_nodes());
  for (int i = 0; i < g.num_nodes(); ++i) {
    const auto& s = g.samples[static_cast<std::size_t>(i)];
    double sum = 0.0;
    for (const int v : s) sum += (mesh.V.row(v) - g.positions.row(i)).norm();
    g.radius(i) = s.empty() ? 0.0 : sum / static_cast<double>(s.size());
  }
  g.normalization = unit_cube_normalization(mesh.V);
  report_progress(options.progress, "skeleton", 1.0);
  result.seconds = clock.seconds();
  return result;
}

}  // namespace skelsym
