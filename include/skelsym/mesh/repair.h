#pragma once
/// \file
/// Turns a real-world triangle mesh into one that MCF skeletonization can use: closed,
/// manifold, consistently oriented, one connected component, no degenerate faces.
/// The repaired mesh is a working proxy: attributes are dropped, and the vertex maps in the
/// report carry results (e.g. skeleton correspondence) back to the input mesh.
/// Steps and their order: docs/mesh_preparation.md.

#include <string>
#include <vector>

#include "skelsym/core/progress.h"
#include "skelsym/core/surface_mesh.h"

namespace skelsym {

/// Options of `repair_for_skeleton`.
struct RepairOptions {
  /// Several components: keep the largest (by face count) instead of failing.
  bool keep_largest_component = false;
  /// Close boundary loops by triangulate + refine + fair (CGAL hole filling).
  bool fill_holes = true;
  /// Largest hole to fill: diameter of the hole's boundary loop (largest distance between two
  /// of its vertices) as a fraction of the mesh's bounding-box diagonal. A larger hole is a
  /// missing part, not a hole: InvalidInput. (The open ends of hsis cylinder.obj: 0.236.)
  double max_hole_diameter = 0.25;
  /// Glue boundary edges that coincide geometrically (meshes split along seams).
  bool stitch_borders = true;
  /// > 0: isotropic remeshing to this target edge length (fraction of the bounding-box
  /// diagonal) after repair, for very coarse meshes (PITFALLS: a 468-vertex pig gives 2 end
  /// nodes raw, 8 after remeshing to 0.01). Moves vertices: `to_input_vertex` is -1 for every
  /// vertex not left exactly at an input position (in practice nearly all). 0 = off.
  double remesh_edge_length = 0.0;
  /// Stage "repair", 0 at the start and 1 at the end, a few steps in between.
  ProgressCallback progress;
};

/// What `repair_for_skeleton` did.
struct RepairReport {
  int input_vertices = 0, input_faces = 0;
  int output_vertices = 0, output_faces = 0;
  int components_before = 0;           ///< connected components of the input (check_mesh)
  int merged_duplicate_vertices = 0;   ///< used input vertices merged into another one there
  int removed_isolated_vertices = 0;   ///< input vertices no face used (even at a used position)
  int removed_degenerate_faces = 0;    ///< repeated vertex (after merging) or zero area
  int removed_duplicate_faces = 0;     ///< faces on the same vertices as an earlier face
  int split_non_manifold_vertices = 0; ///< vertices duplicated so that every vertex has one fan
  int stitched_edges = 0;              ///< boundary edge pairs glued by stitch_borders
  int removed_components = 0;          ///< components dropped by keep_largest_component
  int removed_component_faces = 0;     ///< faces in them
  int filled_holes = 0;
  int unfaired_holes = 0;              ///< holes whose fairing failed (patch kept, refined, flat)
  int added_vertices = 0;              ///< created by hole filling
  bool reversed_orientation = false;   ///< the closed result faced inwards and was flipped
  bool remeshed = false;

  /// Per output vertex: the input vertex at its position (the smallest index a face uses if
  /// the input had several there), or -1 if it was created by hole filling or moved by
  /// remeshing. Kept vertices have exactly the input position.
  std::vector<int> to_input_vertex;
  /// Per input vertex: the output vertex at its position (every input vertex there, merged or
  /// unused, maps to it), or -1 if no output vertex is there (isolated and alone, in a dropped
  /// component, collapsed as degenerate, or moved by remeshing).
  std::vector<int> from_input_vertex;
  /// One line per repair done, for a tool's summary ("filled 3 holes (41 vertices added)").
  std::vector<std::string> actions;
  double seconds = 0;  ///< wall-clock time of the whole call

  /// True when the mesh was modified (any action taken).
  [[nodiscard]] bool changed() const { return !actions.empty(); }
};

/// \brief Repairs `mesh` in place for MCF skeletonization.
///
/// Merges coincident vertices, drops isolated vertices, degenerate and duplicate faces,
/// orients faces consistently, splits non-manifold vertices, stitches borders, optionally
/// keeps the largest component, fills holes, flips an inward-facing result, optionally
/// remeshes. A mesh that is already ready (check_mesh) with one component keeps its vertices
/// (identity maps) and faces; only if it faces inwards are its faces flipped. Remeshing, when
/// asked for, always runs. Deterministic: the same input gives the
/// same output, byte for byte.
/// \param mesh     #V by 3 positions, #F by 3 indices; on return the repaired mesh (V and F
///                 only: UVs, normals, colours and materials are cleared when it changed)
/// \param name     names the input in error messages ("camel_b.obj: ...")
/// \pre every index in [0, #V), finite coordinates
/// \throw InvalidInput when the mesh is empty or has non-finite coordinates or bad indices;
///        when it has several components and `keep_largest_component` is false; when a hole
///        is larger than `max_hole_diameter`; when the result is still not closed, manifold
///        and in one piece. The mesh is left unchanged when this is thrown.
RepairReport repair_for_skeleton(SurfaceMesh& mesh, const RepairOptions& options = {},
                                 const std::string& name = "mesh");

}  // namespace skelsym
