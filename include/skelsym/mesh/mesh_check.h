#pragma once
/// \file
/// Topology and sanity checks of a triangle mesh, without CGAL: what a skeleton extractor needs
/// to know before it runs (closed? manifold? one piece?), in linear time, in every build type.
/// MCF skeletonization silently returns wrong skeletons on open meshes when CGAL's checks are
/// compiled out (PITFALLS.md), so this check is what guards it.

#include <string>
#include <vector>

#include "skelsym/core/surface_mesh.h"

namespace skelsym {

/// Tolerances of `check_mesh`.
struct MeshCheckOptions {
  /// A face is degenerate when twice its area is at most this fraction of its longest edge
  /// squared (i.e. its height is below this fraction of its length), or when it repeats a
  /// vertex index. Scale-free; the default only flags numerically collinear corners.
  double degenerate_relative_area = 1e-12;
};

/// What `check_mesh` found. Counts refer to the mesh as given (indices, not positions: two
/// vertices at the same position are two vertices).
struct MeshCheck {
  int num_vertices = 0;
  int num_faces = 0;
  int num_edges = 0;                ///< undirected edges (distinct vertex pairs used by faces)
  int components = 0;               ///< connected components of faces (sharing a vertex)
  int boundary_edges = 0;           ///< edges with exactly one incident face
  int boundary_loops = 0;           ///< connected pieces of the boundary-edge graph
  int non_manifold_edges = 0;       ///< edges with more than two incident faces
  int non_manifold_vertices = 0;    ///< vertices whose incident faces form more than one fan
  int isolated_vertices = 0;        ///< vertices no face references
  int degenerate_faces = 0;         ///< repeated index or (relatively) zero area
  int inconsistent_edges = 0;       ///< two-face edges traversed in the same direction by both
  int euler_characteristic = 0;     ///< V - E + F over referenced vertices
  /// Total genus (sum over components) when `closed` and manifold, else -1.
  int genus = -1;
  /// Signed enclosed volume (divergence theorem, relative to the centroid of the vertices),
  /// meaningful when `closed` and `oriented`: negative means the faces point inwards.
  double signed_volume = 0.0;
  bool closed = false;              ///< no boundary edge and no non-manifold edge (and F > 0)
  bool manifold = false;            ///< no non-manifold edge or vertex
  bool oriented = false;            ///< no inconsistently oriented edge pair
  /// Closed, manifold, consistently oriented, no degenerate face, no isolated vertex, F > 0.
  /// Several components are allowed here (each one is then closed); `repair_for_skeleton`
  /// additionally requires one component, because the skeleton must be connected.
  bool ready_for_skeleton = false;

  /// One line such as "2032 vertices, 3576 faces, 1 component, 486 boundary edges in 12 loops".
  [[nodiscard]] std::string summary() const;
};

/// \brief Counts components, boundaries, non-manifold and degenerate elements of `mesh`.
///
/// Linear in #V + #F (counting sort of edges, no hashing).
/// \param mesh  #V by 3 positions and #F by 3 indices
/// \throw InvalidInput when a face index is outside [0, #V).
MeshCheck check_mesh(const SurfaceMesh& mesh, const MeshCheckOptions& options = {});

/// \brief Per face, the id of its connected component (faces sharing a vertex are connected).
///
/// Ids are 0..C-1, numbered in order of each component's first face, so they are deterministic.
/// \throw InvalidInput when a face index is outside [0, #V).
std::vector<int> face_components(const SurfaceMesh& mesh);

/// \brief The sub-mesh made of the faces `faces` (in that order) and the vertices they use.
///
/// Vertices keep their relative order. Per-vertex colours, per-face colours, materials,
/// `face_source` and corner attributes (UV, normals, with their full value tables) are carried.
/// \param faces        face indices into `mesh`, each in [0, #F)
/// \param to_input_vertex  if not null, receives per output vertex its index in `mesh`
/// \throw InvalidInput when a face index is out of range.
SurfaceMesh extract_faces(const SurfaceMesh& mesh, const std::vector<int>& faces,
                          std::vector<int>* to_input_vertex = nullptr);

}  // namespace skelsym
