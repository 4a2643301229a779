#pragma once
// Internal to src/io: the pieces every format reader and writer shares. Not installed.

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "skelsym/core/exceptions.h"
#include "skelsym/io/mesh_io.h"

namespace skelsym::io_detail {

// ---------------------------------------------------------------------------------------------
// Errors

[[noreturn]] void throw_io(const std::string& path, const std::string& reason);
[[noreturn]] void throw_invalid(const std::string& path, const std::string& reason);

/// The whole file in memory (one read; parsers then work on a buffer, no iostream >>).
/// \throw IoError missing, a directory, unreadable, or empty
std::string read_file_bytes(const std::string& path);

/// 1-based line of a position in a text buffer (counted only when an error is reported).
int line_of(std::string_view text, std::size_t offset);

// ---------------------------------------------------------------------------------------------
// Numbers

/// Parses the whole token as a double (accepts a leading '+', "nan", "inf").
bool parse_double(std::string_view token, double& out);
/// Parses the whole token as a decimal integer (accepts a leading '+').
bool parse_int64(std::string_view token, std::int64_t& out);
/// True for [+-]digits: OFF's way of telling 0-255 colours from 0-1 floats.
bool is_integer_token(std::string_view token);

/// Appends a double: shortest exact text when precision <= 0, else %.{precision}g.
void append_double(std::string& out, double v, int precision);
/// Like append_double(), but the text always looks like a float ("1.0", not "1"), for formats
/// that read integers differently (OFF colours).
void append_float_token(std::string& out, double v, int precision);
void append_int(std::string& out, std::int64_t v);

// ---------------------------------------------------------------------------------------------
// Text scanning

/// Cursor over a text buffer. Horizontal whitespace is space, tab, \r, \v, \f; '\n' ends lines.
/// With comments on, '#' starts a comment that runs to the end of the line.
class Scanner {
 public:
  Scanner(const std::string& path, std::string_view text, bool hash_comments)
      : path_(path), text_(text), lines_(text), p_(text.data()), end_(text.data() + text.size()),
        comments_(hash_comments) {}

  /// Counts lines in `original` instead (same length as the scanned text, e.g. before OBJ
  /// line continuations were blanked), so messages name the physical line.
  void set_line_source(std::string_view original) { lines_ = original; }

  /// Skips blanks and a comment on the current line; true when at the end of the line or file.
  bool skip_inline();
  /// Skips blanks, comments and newlines.
  void skip_all();
  /// Moves past the next '\n' (or to the end).
  void next_line();
  [[nodiscard]] bool eof() const { return p_ >= end_; }
  /// Moves the cursor to a byte offset of the text.
  void seek(std::size_t offset) { p_ = text_.data() + std::min(offset, text_.size()); }

  /// Next token on the current line (empty at the end of the line).
  std::string_view token_inline();
  /// Next token, crossing lines; empty only at the end of the file.
  std::string_view token();
  /// Rest of the current line, trimmed, comment removed; the cursor moves to the next line.
  std::string_view rest_of_line();

  /// Numbers crossing lines; on failure throw IoError naming `what`.
  double number(const char* what);
  std::int64_t integer(const char* what);

  [[nodiscard]] std::size_t offset() const { return static_cast<std::size_t>(p_ - text_.data()); }
  [[nodiscard]] std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }
  [[nodiscard]] int line() const { return line_of(lines_, offset()); }
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] std::string_view text() const { return text_; }

  /// "<path>: line N: reason", at the cursor or at a given offset.
  [[noreturn]] void fail(const std::string& reason) const;
  [[noreturn]] void fail_at(std::size_t offset, const std::string& reason) const;
  [[noreturn]] void fail_invalid(const std::string& reason) const;
  [[noreturn]] void fail_invalid_at(std::size_t offset, const std::string& reason) const;

 private:
  const std::string& path_;
  std::string_view text_;
  std::string_view lines_;
  const char* p_;
  const char* end_;
  bool comments_;
};

/// IoError when a text file holds a NUL byte: it is binary data under a text extension.
void reject_binary_text(const std::string& path, std::string_view text);

// ---------------------------------------------------------------------------------------------
// What readers produce: polygons with per-corner attribute indices, finished by one function
// that checks indices, drops degenerate faces and triangulates.

struct PolygonSoup {
  std::vector<double> V;      ///< 3 per vertex
  std::vector<double> VC;     ///< 4 per vertex when vc_count > 0 (missing ones padded)
  int vc_count = 0;           ///< vertices that had a colour in the file
  std::vector<double> UV;     ///< 2 per texture coordinate
  std::vector<double> N;      ///< 3 per normal
  bool uv_per_vertex = false; ///< UV/N are indexed by vertex (OFF, PLY): FUV = FN = F
  bool n_per_vertex = false;

  std::vector<int> corner_v;   ///< vertex index per corner (0-based; may be out of range)
  std::vector<int> corner_uv;  ///< per corner, or empty when no face has UV indices
  std::vector<int> corner_n;   ///< per corner, or empty when no face has normal indices
  std::vector<int> face_start{0};  ///< corners of face f: [face_start[f], face_start[f+1])
  std::vector<std::uint8_t> face_has_uv, face_has_n;  ///< per face, when corner_uv/n are used
  std::vector<std::size_t> face_pos;  ///< per face: byte offset in a text file (error lines)

  std::vector<double> FC;        ///< 4 per face when fc_count > 0 (missing ones padded)
  int fc_count = 0;
  std::vector<int> face_material;  ///< per face, or empty; -1 = none
  std::vector<std::string> materials;
  std::string material_library;

  int index_base = 0;         ///< 1 for OBJ and MEDIT: how indices are shown in messages
  bool text_positions = false;  ///< face_pos holds byte offsets into `text`
  std::string_view text;

  [[nodiscard]] int num_vertices() const { return static_cast<int>(V.size() / 3); }
  [[nodiscard]] int num_faces() const { return static_cast<int>(face_start.size()) - 1; }
};

/// Checks indices and values, drops faces with a repeated index, triangulates polygons, and
/// moves everything into a validated SurfaceMesh.
SurfaceMesh finish_mesh(PolygonSoup&& soup, const std::string& path,
                        const MeshReadOptions& options, MeshReadReport& report);

/// Triangulates one polygon (corner positions in order) into local corner triples, keeping its
/// orientation: ear clipping in the best-fit plane, fan when the polygon is degenerate.
void triangulate_polygon(const std::vector<Vec3>& corners, std::vector<int>& triangles_out);

// ---------------------------------------------------------------------------------------------
// Writers' helpers

/// A per-vertex table derived from a corner attribute (for OFF/PLY, which store per vertex).
/// Empty when the mesh lacks the attribute; a warning when seams had to be merged.
std::vector<double> per_vertex_attribute(const SurfaceMesh& mesh, bool normals,
                                         std::vector<std::string>& warnings);

/// True when every colour component is k/255 for an integer k (so 8-bit storage is exact).
bool colors_are_8bit(const MatX4d& C);

/// What a per-vertex format (OFF, PLY) can write of a mesh: per-vertex normals and UVs (empty
/// when absent), whether colours are present and exact in 8 bits. Warns about what is lost
/// (merged seams, materials).
struct PerVertexAttributes {
  std::vector<double> N, UV;
  bool vc = false, fc = false, vc8 = false, fc8 = false;
};
PerVertexAttributes per_vertex_attributes(const SurfaceMesh& mesh, const char* format,
                                          std::vector<std::string>& warnings);

// ---------------------------------------------------------------------------------------------
// Per-format entry points

SurfaceMesh read_obj(const std::string& path, const MeshReadOptions&, MeshReadReport&);
SurfaceMesh read_off(const std::string& path, const MeshReadOptions&, MeshReadReport&);
SurfaceMesh read_ply(const std::string& path, const MeshReadOptions&, MeshReadReport&);
SurfaceMesh read_stl(const std::string& path, const MeshReadOptions&, MeshReadReport&);
SurfaceMesh read_medit(const std::string& path, const MeshReadOptions&, MeshReadReport&);

// Writers return the whole file content; write_mesh() stores it atomically.
std::string format_obj(const SurfaceMesh&, const MeshWriteOptions&, std::vector<std::string>&);
std::string format_off(const SurfaceMesh&, const MeshWriteOptions&, std::vector<std::string>&);
std::string format_ply(const SurfaceMesh&, const MeshWriteOptions&, std::vector<std::string>&);
std::string format_stl(const SurfaceMesh&, const MeshWriteOptions&, std::vector<std::string>&);

}  // namespace skelsym::io_detail
