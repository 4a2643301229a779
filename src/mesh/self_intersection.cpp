// Self-intersection test. CGAL stays in this TU (PITFALLS.md: each CGAL TU costs seconds).
#include "skelsym/mesh/self_intersection.h"

#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "../detail/cgal_hidden_begin.h"
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include "../detail/cgal_hidden_end.h"

#include "skelsym/core/exceptions.h"

namespace skelsym {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
using Face = Mesh::Face_index;

// Stops the enumeration once enough pairs are found.
struct Enough {};

// Counts face pairs into *n and stops the enumeration at `max` (CGAL has no early exit).
struct Counter {
  using iterator_category = std::output_iterator_tag;
  using value_type = void;
  using difference_type = std::ptrdiff_t;
  using pointer = void;
  using reference = void;
  int* n;
  int max;
  Counter& operator*() { return *this; }
  Counter& operator++() { return *this; }
  Counter operator++(int) { return *this; }
  Counter& operator=(const std::pair<Face, Face>&) {
    if (++*n >= max && max > 0) throw Enough{};
    return *this;
  }
};

}  // namespace

int count_self_intersections(const SurfaceMesh& mesh, int max_pairs) {
  const int nv = mesh.num_vertices();
  if ((mesh.F.array() < 0).any() || (mesh.F.array() >= nv).any())
    throw InvalidInput("count_self_intersections: a face index is out of range");
  Mesh m;
  std::vector<Mesh::Vertex_index> vi(static_cast<std::size_t>(nv));
  for (int v = 0; v < nv; ++v) vi[v] = m.add_vertex({mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2)});
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (m.add_face(vi[mesh.F(f, 0)], vi[mesh.F(f, 1)], vi[mesh.F(f, 2)]) == Mesh::null_face())
      throw InvalidInput("count_self_intersections: face " + std::to_string(f) +
                         " cannot be added (non-manifold or inconsistently oriented mesh)");
  int count = 0;
  try {
    CGAL::Polygon_mesh_processing::self_intersections(m, Counter{&count, max_pairs});
  } catch (const Enough&) {
  }
  return count;
}

}  // namespace skelsym
