// Mesh repair for skeletonization. All CGAL of this module lives in this one TU (it costs
// 30-40 s to compile; PITFALLS.md).

#include "skelsym/mesh/repair.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <sstream>
#include <tuple>

#include "../detail/cgal_hidden_begin.h"
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/repair.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/stitch_borders.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>
#include "../detail/cgal_hidden_end.h"

#include "skelsym/core/exceptions.h"
#include "skelsym/core/stopwatch.h"
#include "skelsym/mesh/mesh_check.h"

namespace skelsym {
namespace {

// Epick: Simple_cartesian breaks hole filling (PITFALLS.md).
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using VertexIndex = Mesh::Vertex_index;
using HalfedgeIndex = Mesh::Halfedge_index;
using FaceIndex = Mesh::Face_index;
namespace PMP = CGAL::Polygon_mesh_processing;

std::string count_of(std::size_t n, const char* one, const char* many) {
  std::ostringstream s;
  s << n << ' ' << (n == 1 ? one : many);
  return s.str();
}

/// Strict lexicographic order of positions; -0.0 and 0.0 are equal, as for operator==.
bool position_less(const Vec3& a, const Vec3& b) {
  if (a.x() != b.x()) return a.x() < b.x();
  if (a.y() != b.y()) return a.y() < b.y();
  return a.z() < b.z();
}

/// Exact position -> input vertex lookup over sorted, distinct positions. Vertices that CGAL
/// keeps are never moved, so an exact match identifies them whatever CGAL renumbered; a
/// sorted vector (not a hash or an address-keyed map) keeps this deterministic.
class PositionIndex {
 public:
  void add(const Vec3& p, int id) { entries_.push_back({p, id}); }
  void finish() {
    std::sort(entries_.begin(), entries_.end(),
              [](const Entry& a, const Entry& b) { return position_less(a.p, b.p); });
  }
  /// The id at exactly `p`, or -1.
  [[nodiscard]] int find(const Vec3& p) const {
    auto it = std::lower_bound(entries_.begin(), entries_.end(), p,
                               [](const Entry& e, const Vec3& q) { return position_less(e.p, q); });
    if (it == entries_.end() || position_less(p, it->p)) return -1;
    return it->id;
  }

 private:
  struct Entry {
    Vec3 p;
    int id;
  };
  std::vector<Entry> entries_;
};

Vec3 to_vec(const Point& p) { return Vec3(p.x(), p.y(), p.z()); }

/// Largest distance between two vertices of the boundary cycle through border halfedge `h`:
/// exact up to 4096 vertices (quadratic, still only milliseconds), above that the diagonal of
/// the cycle's bounding box (an upper bound, so a huge hole is never filled by mistake). A
/// box diagonal alone would overstate a round hole by up to sqrt(2) and refuse the caps of
/// an open tube.
double hole_diameter(const Mesh& sm, HalfedgeIndex h) {
  std::vector<Vec3> p;
  for (const HalfedgeIndex g : CGAL::halfedges_around_face(h, sm))
    p.push_back(to_vec(sm.point(sm.target(g))));
  if (p.size() > 4096) {
    Vec3 lo = p[0], hi = p[0];
    for (const Vec3& q : p) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    return (hi - lo).norm();
  }
  double best = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      best = std::max(best, (p[i] - p[j]).squaredNorm());
  return std::sqrt(best);
}

}  // namespace

RepairReport repair_for_skeleton(SurfaceMesh& mesh, const RepairOptions& options,
                                 const std::string& name) {
  const Stopwatch clock;
  report_progress(options.progress, "repair", 0.0);
  RepairReport report;
  const int nv = mesh.num_vertices();
  const int nf = mesh.num_faces();
  report.input_vertices = nv;
  report.input_faces = nf;
  if (nv == 0 || nf == 0) throw InvalidInput(name + ": empty mesh (no faces)");
  if (!mesh.V.allFinite()) throw InvalidInput(name + ": non-finite vertex coordinates");
  if (!(options.max_hole_diameter >= 0.0))
    throw InvalidInput("repair: max_hole_diameter must be >= 0");
  if (!(options.remesh_edge_length >= 0.0) || !std::isfinite(options.remesh_edge_length))
    throw InvalidInput("repair: remesh_edge_length must be >= 0");

  MeshCheck before;
  try {
    before = check_mesh(mesh);
  } catch (const InvalidInput& e) {
    throw InvalidInput(name + ": " + e.what());
  }
  report.components_before = before.components;

  auto finish_identity = [&]() {
    report.output_vertices = nv;
    report.output_faces = nf;
    report.to_input_vertex.resize(nv);
    std::iota(report.to_input_vertex.begin(), report.to_input_vertex.end(), 0);
    report.from_input_vertex = report.to_input_vertex;
    report.seconds = clock.seconds();
    report_progress(options.progress, "repair", 1.0);
    return report;
  };
  // Already fit: leave the vertices alone, so that a clean input is never perturbed (and this
  // is fast). Only an inward-facing mesh (common3d horse.ply) gets its faces flipped: later
  // stages (SDF rays, symmetrization normals) assume outward normals.
  if (before.ready_for_skeleton && before.components == 1 && options.remesh_edge_length <= 0.0) {
    if (before.signed_volume < 0.0) {
      mesh.F.col(1).swap(mesh.F.col(2));
      report.reversed_orientation = true;
      report.actions.push_back("reversed the orientation (faces pointed inwards)");
    }
    return finish_identity();
  }

  // 1. Merge coincident vertices ourselves, so that the map back to the input is known
  //    exactly (CGAL's soup repair gives no map). The representative of a position is its
  //    smallest used index (the smallest index if none is used).
  std::vector<char> used_itself(nv, 0);
  for (int f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) used_itself[mesh.F(f, c)] = 1;
  std::vector<int> order(nv);
  std::iota(order.begin(), order.end(), 0);
  auto pos = [&](int v) -> Vec3 { return mesh.V.row(v).transpose(); };
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const Vec3 pa = pos(a), pb = pos(b);
    if (position_less(pa, pb)) return true;
    if (position_less(pb, pa)) return false;
    if (used_itself[a] != used_itself[b]) return used_itself[a] > used_itself[b];
    return a < b;
  });
  std::vector<int> representative(nv);
  for (int k = 0; k < nv; ++k) {
    const int v = order[k];
    representative[v] =
        (k > 0 && !position_less(pos(order[k - 1]), pos(v))) ? representative[order[k - 1]] : v;
  }
  std::vector<char> referenced(nv, 0);  // per representative: some face uses this position
  for (int v = 0; v < nv; ++v)
    if (used_itself[v]) referenced[representative[v]] = 1;

  // Soup points: one per used position, in order of representative index (deterministic and
  // close to the input order).
  std::vector<int> soup_index(nv, -1);
  std::vector<Point> points;
  PositionIndex input_position;
  for (int v = 0; v < nv; ++v)
    if (representative[v] == v && referenced[v]) {
      soup_index[v] = static_cast<int>(points.size());
      points.emplace_back(mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2));
      input_position.add(pos(v), v);
    }
  input_position.finish();
  // An unused vertex is "isolated" even when a used one sits at its position (it is still
  // mapped to that one in from_input_vertex).
  for (int v = 0; v < nv; ++v) {
    if (!used_itself[v])
      ++report.removed_isolated_vertices;
    else if (representative[v] != v)
      ++report.merged_duplicate_vertices;
  }

  std::vector<std::array<std::size_t, 3>> polygons;
  polygons.reserve(nf);
  for (int f = 0; f < nf; ++f) {
    std::array<std::size_t, 3> p;
    for (int c = 0; c < 3; ++c)
      p[c] = static_cast<std::size_t>(soup_index[representative[mesh.F(f, c)]]);
    if (p[0] == p[1] || p[1] == p[2] || p[0] == p[2]) {
      ++report.removed_degenerate_faces;
      continue;
    }
    polygons.push_back(p);
  }
  if (polygons.empty()) throw InvalidInput(name + ": every face is degenerate");

  // Components as the user sees them (after merging coincident vertices, before CGAL splits
  // non-manifold vertices): fail early, with the count check_mesh would give on a welded mesh.
  const auto components_message = [&](std::size_t n, const char* when) {
    std::ostringstream msg;
    msg << name << ": " << n << " connected components" << when
        << "; skeleton extraction needs one (use --largest-component)";
    return msg.str();
  };
  if (!options.keep_largest_component) {
    SurfaceMesh welded;
    welded.V = MatX3d::Zero(static_cast<Eigen::Index>(points.size()), 3);  // only counted
    welded.F.resize(static_cast<Eigen::Index>(polygons.size()), 3);
    for (std::size_t i = 0; i < polygons.size(); ++i)
      for (int c = 0; c < 3; ++c)
        welded.F(static_cast<Eigen::Index>(i), c) = static_cast<int>(polygons[i][c]);
    const std::vector<int> comp = face_components(welded);
    const int n_cc = comp.empty() ? 0 : *std::max_element(comp.begin(), comp.end()) + 1;
    if (n_cc > 1) throw InvalidInput(components_message(static_cast<std::size_t>(n_cc), ""));
  }

  // 2. Soup repair (here: duplicate faces, also with opposite orientation), then consistent
  //    orientation, which duplicates points where the soup is not manifold.
  {
    const std::size_t n_before = polygons.size();
    PMP::repair_polygon_soup(points, polygons);
    report.removed_duplicate_faces = static_cast<int>(n_before - polygons.size());
  }
  std::vector<std::array<Vec3, 3>> soup_corners(polygons.size());
  for (std::size_t i = 0; i < polygons.size(); ++i)
    for (int c = 0; c < 3; ++c) soup_corners[i][c] = to_vec(points[polygons[i][c]]);
  {
    const std::size_t n_points = points.size();
    PMP::orient_polygon_soup(points, polygons);
    report.split_non_manifold_vertices += static_cast<int>(points.size() - n_points);
  }
  int reoriented = 0;
  for (std::size_t i = 0; i < polygons.size(); ++i)
    if (to_vec(points[polygons[i][0]]) != soup_corners[i][0] ||
        to_vec(points[polygons[i][1]]) != soup_corners[i][1])
      ++reoriented;
  soup_corners.clear();
  if (!PMP::is_polygon_soup_a_polygon_mesh(polygons))
    throw InvalidInput(name + ": the faces cannot be oriented into a manifold surface");
  Mesh sm;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, sm);
  points.clear();
  polygons.clear();
  report_progress(options.progress, "repair", 0.3);

  // Vertices made by hole filling are never input vertices, even if they land on one.
  auto created = sm.add_property_map<VertexIndex, bool>("v:skelsym_created", false).first;

  // 3. Mesh-level repair.
  if (options.stitch_borders)
    report.stitched_edges = static_cast<int>(PMP::stitch_borders(sm));
  report.removed_isolated_vertices += static_cast<int>(PMP::remove_isolated_vertices(sm));
  {
    const auto n_before = sm.number_of_faces();
    PMP::remove_degenerate_faces(sm);
    sm.collect_garbage();
    report.removed_degenerate_faces += static_cast<int>(n_before - sm.number_of_faces());
    PMP::remove_isolated_vertices(sm);
  }
  report.split_non_manifold_vertices +=
      static_cast<int>(PMP::duplicate_non_manifold_vertices(sm));
  sm.collect_garbage();
  report_progress(options.progress, "repair", 0.5);

  // 4. One component: the skeleton must be connected, even when each component is closed.
  {
    auto fcc = sm.add_property_map<FaceIndex, std::size_t>("f:skelsym_cc", 0).first;
    const std::size_t n_cc = PMP::connected_components(sm, fcc);
    if (n_cc > 1) {
      if (!options.keep_largest_component)  // pieces that only touched at a vertex
        throw InvalidInput(
            components_message(n_cc, " after splitting non-manifold vertices"));
      const auto n_faces = sm.number_of_faces();
      report.removed_components =
          static_cast<int>(PMP::keep_largest_connected_components(sm, 1));
      sm.collect_garbage();
      report.removed_component_faces = static_cast<int>(n_faces - sm.number_of_faces());
    }
    sm.remove_property_map(fcc);
  }

  // 5. Holes: all are measured before any is filled, so a too-large one fails fast and the
  //    message names the largest.
  const CGAL::Bbox_3 box = PMP::bbox(sm);
  const double diagonal = std::sqrt(CGAL::square(box.xmax() - box.xmin()) +
                                    CGAL::square(box.ymax() - box.ymin()) +
                                    CGAL::square(box.zmax() - box.zmin()));
  if (options.fill_holes) {
    std::vector<HalfedgeIndex> cycles;
    PMP::extract_boundary_cycles(sm, std::back_inserter(cycles));
    double largest = 0.0;
    int largest_edges = 0;
    for (const HalfedgeIndex h : cycles) {
      const double d = hole_diameter(sm, h) / diagonal;
      if (d > largest) {
        largest = d;
        largest_edges = static_cast<int>(CGAL::halfedges_around_face(h, sm).size());
      }
    }
    if (largest > options.max_hole_diameter) {
      std::ostringstream msg;
      msg << name << ": a hole of " << std::setprecision(2) << largest
          << " x the bounding-box diagonal (" << largest_edges
          << " boundary edges) is larger than max_hole_diameter " << options.max_hole_diameter
          << "; it is a missing part, not a hole";
      throw InvalidInput(msg.str());
    }
    const std::size_t n_vertices = sm.number_of_vertices();
    for (std::size_t i = 0; i < cycles.size(); ++i) {
      const HalfedgeIndex h = cycles[i];
      if (!sm.is_border(h)) continue;
      std::vector<FaceIndex> new_faces;
      std::vector<VertexIndex> new_vertices;
      bool faired = false;
      std::tie(faired, std::ignore, std::ignore) = PMP::triangulate_refine_and_fair_hole(
          sm, h, std::back_inserter(new_faces), std::back_inserter(new_vertices));
      if (new_faces.empty()) {
        // The Delaunay-restricted search found no triangulation: try the full search, and
        // keep the patch coarse (refining a patch that barely exists does not help).
        PMP::triangulate_hole(sm, h, std::back_inserter(new_faces),
                              CGAL::parameters::use_delaunay_triangulation(false));
        faired = true;
      }
      if (new_faces.empty()) continue;  // still open: the final check reports it
      ++report.filled_holes;
      if (!faired) ++report.unfaired_holes;
      for (const VertexIndex v : new_vertices) created[v] = true;
      report_progress(options.progress, "repair",
                      0.5 + 0.4 * static_cast<double>(i + 1) / static_cast<double>(cycles.size()));
    }
    report.added_vertices = static_cast<int>(sm.number_of_vertices() - n_vertices);
  }

  if (options.remesh_edge_length > 0.0) {
    const double target = options.remesh_edge_length * diagonal;
    PMP::isotropic_remeshing(faces(sm), target, sm,
                             CGAL::parameters::number_of_iterations(3));
    sm.collect_garbage();
    report.remeshed = true;
  }
  sm.collect_garbage();

  // 6. Back to plain matrices, flip an inward result, then refuse anything MCF would get
  //    silently wrong.
  SurfaceMesh out;
  out.V.resize(static_cast<Eigen::Index>(sm.number_of_vertices()), 3);
  out.F.resize(static_cast<Eigen::Index>(sm.number_of_faces()), 3);
  for (const VertexIndex v : sm.vertices()) {
    const Point& p = sm.point(v);
    out.V.row(static_cast<int>(v)) << p.x(), p.y(), p.z();
  }
  for (const FaceIndex f : sm.faces()) {
    int c = 0;
    for (const VertexIndex v : CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      if (c == 3) throw SolverError(name + ": repair produced a non-triangle face");
      out.F(static_cast<int>(f), c++) = static_cast<int>(v);
    }
  }
  MeshCheck after = check_mesh(out);
  // MCF does not care, but later stages (SDF rays, symmetrization normals) assume outward.
  if (after.closed && after.oriented && after.signed_volume < 0.0) {
    out.F.col(1).swap(out.F.col(2));
    after.signed_volume = -after.signed_volume;
    report.reversed_orientation = true;
  }
  if (!after.ready_for_skeleton || after.components != 1) {
    std::ostringstream msg;
    msg << name << ": ";
    if (after.boundary_loops > 0)
      msg << "still open after repair: "
          << count_of(after.boundary_loops, "boundary loop", "boundary loops") << " left"
          << (options.fill_holes ? "" : " (hole filling is off)");
    else
      msg << "still not fit for skeleton extraction after repair: " << after.summary();
    throw InvalidInput(msg.str());
  }

  // 7. Vertex maps.
  const int out_nv = out.num_vertices();
  report.to_input_vertex.assign(out_nv, -1);
  std::vector<int> first_output(nv, -1);  // per representative
  for (int v = 0; v < out_nv; ++v) {
    if (created[VertexIndex(static_cast<Mesh::size_type>(v))]) continue;
    const int id = input_position.find(out.V.row(v).transpose());
    report.to_input_vertex[v] = id;
    if (id >= 0 && first_output[id] < 0) first_output[id] = v;
  }
  report.from_input_vertex.assign(nv, -1);
  for (int v = 0; v < nv; ++v) report.from_input_vertex[v] = first_output[representative[v]];
  report.output_vertices = out_nv;
  report.output_faces = out.num_faces();

  // 8. Summary lines, in the order the steps ran.
  auto& a = report.actions;
  if (report.merged_duplicate_vertices)
    a.push_back("merged " + count_of(report.merged_duplicate_vertices, "duplicate vertex",
                                     "duplicate vertices"));
  if (report.removed_isolated_vertices)
    a.push_back("removed " + count_of(report.removed_isolated_vertices, "isolated vertex",
                                      "isolated vertices"));
  if (report.removed_degenerate_faces)
    a.push_back("removed " + count_of(report.removed_degenerate_faces, "degenerate face",
                                      "degenerate faces"));
  if (report.removed_duplicate_faces)
    a.push_back("removed " + count_of(report.removed_duplicate_faces, "duplicate face",
                                      "duplicate faces"));
  if (reoriented)
    a.push_back("reoriented " + count_of(reoriented, "face", "faces") + " consistently");
  if (report.split_non_manifold_vertices)
    a.push_back("split " + count_of(report.split_non_manifold_vertices, "non-manifold vertex",
                                    "non-manifold vertices"));
  if (report.stitched_edges)
    a.push_back("stitched " + count_of(report.stitched_edges, "border edge pair",
                                       "border edge pairs"));
  if (report.removed_components)
    a.push_back("kept the largest of " + std::to_string(report.removed_components + 1) +
                " components (removed " +
                count_of(report.removed_component_faces, "face", "faces") + ")");
  if (report.filled_holes) {
    a.push_back("filled " + count_of(report.filled_holes, "hole", "holes") + " (" +
                count_of(report.added_vertices, "vertex", "vertices") + " added)");
    if (report.unfaired_holes)
      a.push_back("fairing failed on " + count_of(report.unfaired_holes, "hole", "holes") +
                  " (refined flat patches kept)");
  }
  if (report.reversed_orientation) a.push_back("reversed the orientation (faces pointed inwards)");
  if (report.remeshed) {
    std::ostringstream s;
    s << "remeshed to edge length " << options.remesh_edge_length << " x diagonal ("
      << out_nv << " vertices, " << out.num_faces() << " faces)";
    a.push_back(s.str());
  }
  // A mesh that needed no change in substance (e.g. it was only not "ready" because of
  // nothing we alter) still gets the rebuilt V/F; the caller keeps the input anyway.
  mesh = std::move(out);
  report.seconds = clock.seconds();
  report_progress(options.progress, "repair", 1.0);
  return report;
}

}  // namespace skelsym
