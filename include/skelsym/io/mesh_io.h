#pragma once
/// \file
/// Reading and writing triangle meshes: OBJ, OFF, PLY, STL (read/write) and MEDIT .mesh (read).
///
/// Our own parsers, not CGAL's or OpenMesh's, so that every malformed file ends in one of two
/// exceptions with a message naming the file and (for text formats) the line. What each format
/// keeps and loses is tabulated in docs/io.md.

#include <string>
#include <vector>

#include "skelsym/core/surface_mesh.h"

namespace skelsym {

/// The mesh file formats skelsym knows, chosen by file extension.
enum class MeshFormat { Obj, Off, Ply, Stl, Medit };

/// \brief The format of a mesh file from its extension (.obj .off .ply .stl .mesh, any case).
/// \param path  file name; only its extension is looked at, the file need not exist
/// \throw IoError "<path>: unknown mesh format '.foo' (expected .obj, .off, .ply, .stl, .mesh)"
MeshFormat mesh_format_from_path(const std::string& path);

/// Options for read_mesh().
struct MeshReadOptions {
  /// Polygons with more than 3 corners are split into triangles (ear clipping in the
  /// polygon's plane, fan as fallback) and `SurfaceMesh::face_source` records the input face of
  /// every triangle. When false such a polygon is an InvalidInput error.
  bool triangulate_polygons = true;
  /// A file without faces (a point set: OBJ with only `v` lines, a vertex-only PLY) is an
  /// InvalidInput error unless this is false.
  bool require_faces = true;
};

/// What read_mesh() changed or ignored on the way; nothing here is an error.
struct MeshReadReport {
  int triangulated_polygons = 0;     ///< input faces with more than 3 corners that were split
  int dropped_degenerate_faces = 0;  ///< input faces dropped because a vertex index repeats
  std::vector<std::string> warnings; ///< one line each: ignored records, dropped attributes, ...
};

/// \brief Reads a triangle mesh; the format follows the file extension (mesh_format_from_path()).
///
/// Faces that repeat a vertex index are dropped (and counted in the report); zero-area faces
/// with distinct indices are kept, repair is a separate step. Attributes the file carries are
/// kept (see SurfaceMesh); an attribute present on only some vertices/faces is dropped with a
/// warning rather than invented. The result passes validate_mesh().
///
/// \param path     file to read
/// \param options  see MeshReadOptions
/// \param report   if not null, filled with counts and warnings
/// \return the mesh, #V by 3 positions and #F by 3 0-based indices plus optional attributes
/// \throw IoError the file is missing, unreadable, of unknown extension, truncated, or does not
///        follow its format (counts that do not match, garbage, a header that claims more data
///        than the file holds); message "<path>: line N: reason" where a line is known
/// \throw InvalidInput the file is well-formed but the mesh is unusable: no vertices or faces,
///        NaN/inf coordinates, an index out of range
SurfaceMesh read_mesh(const std::string& path, const MeshReadOptions& options = {},
                      MeshReadReport* report = nullptr);

/// Options for write_mesh().
struct MeshWriteOptions {
  bool binary = false;  ///< PLY (little endian, double coordinates) and STL; ignored otherwise
  /// Significant digits of ASCII floating-point numbers. 0 writes the shortest text that reads
  /// back to the same double (std::to_chars), which is exact and deterministic.
  int precision = 0;
};

/// What write_mesh() could not store in the chosen format (e.g. face colours in OBJ).
struct MeshWriteReport {
  std::vector<std::string> warnings;  ///< one line per attribute lost or approximated
};

/// \brief Writes a mesh; the format follows the file extension. MEDIT .mesh is read-only.
///
/// The file is replaced atomically (write_file_atomically()): on any error the previous file,
/// if any, is left untouched. The same mesh always gives the same bytes.
///
/// \param path     output file
/// \param mesh     the mesh; must pass validate_mesh()
/// \param options  see MeshWriteOptions
/// \param report   if not null, receives warnings about attributes the format cannot hold
/// \throw InvalidInput the mesh fails validate_mesh(), or (binary STL) a coordinate exceeds
///        32-bit float range
/// \throw IoError unknown or read-only format, or the file cannot be written
void write_mesh(const std::string& path, const SurfaceMesh& mesh,
                const MeshWriteOptions& options = {}, MeshWriteReport* report = nullptr);

/// \brief Checks that a mesh is internally consistent before an algorithm or a writer uses it.
///
/// Checks: at least one vertex and one face; finite positions, UVs, normals and colours;
/// F, FUV, FN indices in range; attribute tables sized as SurfaceMesh documents;
/// face_source and face_material of size #F or empty, face_material entries in
/// [-1, #materials) (-1: no material).
/// \param mesh  the mesh to check
/// \param name  prefix of the error message, usually the file name
/// \throw InvalidInput "<name>: reason" on the first problem found
void validate_mesh(const SurfaceMesh& mesh, const std::string& name);

}  // namespace skelsym
