#pragma once
/// \file
/// The triangle mesh container that I/O, repair, skeletonization and symmetrization share.
/// Plain matrices in libigl's spirit, plus the attributes the file formats carry, so that a
/// read-write round trip keeps them.

#include <string>
#include <vector>

#include "skelsym/core/types.h"

namespace skelsym {

/// A triangle mesh with optional attributes. An attribute is absent when its matrix is empty.
///
/// Corner attributes (UVs, normals) follow OBJ: their own value table plus one index triple
/// per face, so seams survive. Formats that store them per vertex (PLY, OFF) read into the same
/// layout with `FUV == F` / `FN == F`.
struct SurfaceMesh {
  MatX3d V;   ///< #V by 3 vertex positions
  MatX3i F;   ///< #F by 3 vertex indices (0-based), counter-clockwise seen from outside

  MatX2d UV;  ///< #UV by 2 texture coordinates, or empty
  MatX3i FUV; ///< #F by 3 indices into UV, or empty
  MatX3d N;   ///< #N by 3 normals, or empty
  MatX3i FN;  ///< #F by 3 indices into N, or empty

  MatX4d VC;  ///< #V by 4 vertex colours RGBA in [0, 1], or empty
  MatX4d FC;  ///< #F by 4 face colours RGBA in [0, 1], or empty

  /// Index of the polygon each triangle came from (#F), when the file had larger polygons that
  /// were triangulated on reading; empty when every input face was a triangle.
  std::vector<int> face_source;

  /// OBJ material library name and per-face material index into `materials` (or empty).
  std::string material_library;
  std::vector<std::string> materials;
  std::vector<int> face_material;

  [[nodiscard]] int num_vertices() const { return static_cast<int>(V.rows()); }
  [[nodiscard]] int num_faces() const { return static_cast<int>(F.rows()); }
  [[nodiscard]] bool has_uv() const { return UV.rows() > 0 && FUV.rows() == F.rows(); }
  [[nodiscard]] bool has_normals() const { return N.rows() > 0 && FN.rows() == F.rows(); }
  [[nodiscard]] bool has_vertex_colors() const { return VC.rows() == V.rows() && VC.rows() > 0; }
  [[nodiscard]] bool has_face_colors() const { return FC.rows() == F.rows() && FC.rows() > 0; }
};

}  // namespace skelsym
