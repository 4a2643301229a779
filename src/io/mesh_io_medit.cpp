// MEDIT .mesh (ASCII, as written by TetGen, Gmsh, libigl): keeps the `Vertices` and the
// `Triangles` block (the boundary surface of a tet mesh); every other block of known layout is
// skipped. Read only.

#include <cctype>
#include <climits>
#include <cmath>

#include "mesh_io_detail.h"

namespace skelsym::io_detail {
namespace {

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

// Numbers per record of the blocks we skip; `dim` stands for the mesh dimension. A block not
// in this table cannot be skipped safely, so it is an error rather than a guess.
int skipped_block_arity(std::string_view k, int dim) {
  static const std::pair<const char*, int> kBlocks[] = {
      {"Edges", 3},          {"Quadrilaterals", 5},  {"Tetrahedra", 5},
      {"Hexahedra", 9},      {"Prisms", 7},          {"Pyramids", 6},
      {"Corners", 1},        {"Ridges", 1},          {"RequiredVertices", 1},
      {"RequiredEdges", 1},  {"RequiredTriangles", 1}, {"RequiredQuadrilaterals", 1},
      {"NormalAtVertices", 2}, {"NormalAtTriangleVertices", 3}, {"TangentAtVertices", 2},
      {"TangentAtEdgeVertices", 3}, {"Normals", -1}, {"Tangents", -1}};
  for (const auto& [name, arity] : kBlocks) {
    if (iequals(k, name)) return arity < 0 ? dim : arity;
  }
  return 0;
}

}  // namespace

SurfaceMesh read_medit(const std::string& path, const MeshReadOptions& options,
                       MeshReadReport& report) {
  const std::string data = read_file_bytes(path);
  reject_binary_text(path, data);
  Scanner sc(path, data, true);
  PolygonSoup s;
  s.index_base = 1;
  s.text_positions = true;
  s.text = data;

  int dim = 3;
  bool have_version = false, have_vertices = false, have_triangles = false;
  // Every record needs at least two bytes per number: a count that cannot fit is a lie.
  auto read_count = [&](const char* block, int arity) {
    const std::size_t at = (sc.skip_all(), sc.offset());
    const std::int64_t n = sc.integer("record count");
    if (n < 0 || n > INT_MAX / 4) sc.fail_at(at, "bad record count in " + std::string(block));
    if (static_cast<double>(n) * 2.0 * arity > static_cast<double>(sc.remaining()) + 1.0) {
      sc.fail_at(at, std::string(block) + " claims " + std::to_string(n) +
                         " records, more than the file holds (truncated?)");
    }
    return n;
  };
  while (true) {
    const std::size_t at = (sc.skip_all(), sc.offset());
    const std::string_view k = sc.token();
    if (k.empty()) break;
    if (iequals(k, "End")) break;
    if (iequals(k, "MeshVersionFormatted")) {
      sc.integer("mesh version");
      have_version = true;
    } else if (iequals(k, "Dimension")) {
      const std::int64_t d = sc.integer("dimension");
      if (d != 2 && d != 3) sc.fail_at(at, "unsupported dimension " + std::to_string(d));
      dim = static_cast<int>(d);
    } else if (iequals(k, "Vertices")) {
      if (have_vertices) sc.fail_at(at, "second Vertices block");
      have_vertices = true;
      const std::int64_t n = read_count("Vertices", dim + 1);
      s.V.reserve(static_cast<std::size_t>(n) * 3);
      for (std::int64_t i = 0; i < n; ++i) {
        const std::size_t vat = (sc.skip_all(), sc.offset());
        double p[3] = {0, 0, 0};
        for (int c = 0; c < dim; ++c) p[c] = sc.number("vertex coordinate");
        sc.integer("vertex reference");
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
          sc.fail_invalid_at(vat, "vertex " + std::to_string(i + 1) +
                                      " has a non-finite coordinate");
        }
        s.V.insert(s.V.end(), p, p + 3);
      }
    } else if (iequals(k, "Triangles")) {
      if (have_triangles) sc.fail_at(at, "second Triangles block");
      have_triangles = true;
      const std::int64_t n = read_count("Triangles", 4);
      s.corner_v.reserve(static_cast<std::size_t>(n) * 3);
      for (std::int64_t i = 0; i < n; ++i) {
        const std::size_t tat = (sc.skip_all(), sc.offset());
        for (int c = 0; c < 3; ++c) {
          const std::int64_t idx = sc.integer("vertex index");
          // Out-of-range values are reported by finish_mesh() with this line.
          s.corner_v.push_back(idx >= 1 && idx <= INT_MAX ? static_cast<int>(idx - 1) : -1);
        }
        sc.integer("triangle reference");
        s.face_start.push_back(static_cast<int>(s.corner_v.size()));
        s.face_pos.push_back(tat);
      }
    } else if (const int arity = skipped_block_arity(k, dim); arity > 0) {
      const std::string block(k);
      const std::int64_t n = read_count(block.c_str(), arity);
      for (std::int64_t i = 0; i < n * arity; ++i) sc.number("value");
      if (iequals(block, "Quadrilaterals") && n > 0) {
        report.warnings.push_back(std::to_string(n) + " MEDIT quadrilaterals ignored");
      }
    } else {
      sc.fail_at(at, "unsupported MEDIT keyword '" + std::string(k.substr(0, 30)) + "'");
    }
  }
  if (!have_version) throw_io(path, "not a MEDIT file (no MeshVersionFormatted)");
  if (!have_vertices) throw_io(path, "MEDIT file has no Vertices block");
  if (!have_triangles && options.require_faces) {
    throw_invalid(path, "MEDIT file has no Triangles block (no surface)");
  }
  // A tet mesh's interior vertices stay (indices keep matching the file) but no triangle uses
  // them; say so, since most algorithms want them removed.
  std::vector<char> used(static_cast<std::size_t>(s.num_vertices()), 0);
  for (int v : s.corner_v) {
    if (v >= 0 && v < s.num_vertices()) used[static_cast<std::size_t>(v)] = 1;
  }
  const auto unused = std::count(used.begin(), used.end(), 0);
  if (unused > 0 && !s.corner_v.empty()) {
    report.warnings.push_back(std::to_string(unused) +
                              " vertices not used by any triangle (volume interior), kept");
  }
  return finish_mesh(std::move(s), path, options, report);
}

}  // namespace skelsym::io_detail
