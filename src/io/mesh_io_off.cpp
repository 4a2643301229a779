// Geomview OFF and its variants [ST][C][N][4]OFF (ASCII). Vertex line:
//   x y z [w if 4] [nx ny nz if N] [r g b [a] if C] [s t if ST]
// Face line: n i_1 .. i_n [r g b [a]]. Colours are integers 0-255 or floats 0-1.

#include <climits>
#include <cmath>

#include "mesh_io_detail.h"

namespace skelsym::io_detail {
namespace {

struct OffHeader {
  bool st = false, color = false, normal = false, homogeneous = false;
};

bool parse_header(std::string_view t, OffHeader& h) {
  auto eat = [&](std::string_view p) {
    if (t.substr(0, p.size()) != p) return false;
    t.remove_prefix(p.size());
    return true;
  };
  h.st = eat("ST");
  h.color = eat("C");
  h.normal = eat("N");
  h.homogeneous = eat("4");
  return t == "OFF";
}

// OFF colours: all-integer tuples are 0-255, anything with a decimal point is 0-1.
void parse_color(Scanner& sc, std::size_t at, const std::string_view* tok, int n, double out[4]) {
  bool ints = true;
  for (int k = 0; k < n; ++k) ints = ints && is_integer_token(tok[k]);
  out[3] = 1.0;
  for (int k = 0; k < n; ++k) {
    double v = 0;
    if (!parse_double(tok[k], v)) {
      sc.fail_at(at, "bad colour value '" + std::string(tok[k].substr(0, 40)) + "'");
    }
    if (!std::isfinite(v)) sc.fail_invalid_at(at, "non-finite colour value");
    out[k] = ints ? v / 255.0 : v;
  }
}

void append_color(std::string& out, const MatX4d& C, Eigen::Index i, bool eight_bit,
                  int precision) {
  for (int k = 0; k < 4; ++k) {
    out += ' ';
    if (eight_bit) {
      append_int(out, static_cast<std::int64_t>(std::lround(C(i, k) * 255.0)));
    } else {
      append_float_token(out, C(i, k), precision);
    }
  }
}

}  // namespace

SurfaceMesh read_off(const std::string& path, const MeshReadOptions& options,
                     MeshReadReport& report) {
  const std::string data = read_file_bytes(path);
  reject_binary_text(path, data);
  Scanner sc(path, data, true);

  OffHeader h;
  sc.skip_all();
  const std::size_t header_at = sc.offset();
  std::string_view first = sc.token_inline();
  std::int64_t nv = 0, nf = 0;
  if (is_integer_token(first)) {
    // Geomview allows omitting the keyword; the counts come first.
    report.warnings.push_back("OFF header keyword missing; read as plain OFF");
    parse_int64(first, nv);
  } else {
    if (first == "nOFF") sc.fail_at(header_at, "nOFF (arbitrary dimension) is not supported");
    if (!parse_header(first, h)) {
      sc.fail_at(header_at, "not an OFF file (header '" + std::string(first.substr(0, 20)) +
                                "', expected [ST][C][N][4]OFF)");
    }
    // The counts may follow the keyword on the same line ("OFF 8 12 0").
    const std::size_t count_at = sc.offset();
    const std::string_view next = sc.token_inline();
    if (next == "BINARY") sc.fail_at(header_at, "binary OFF is not supported");
    if (next.empty()) {
      nv = sc.integer("vertex count");
    } else if (!parse_int64(next, nv)) {
      sc.fail_at(count_at, "bad vertex count '" + std::string(next.substr(0, 20)) + "'");
    }
  }
  nf = sc.integer("face count");
  // The edge count is informative only (and often 0 or wrong); it may be missing.
  const std::string_view edges = sc.token_inline();
  std::int64_t ne = 0;
  if (!edges.empty() && !parse_int64(edges, ne)) sc.fail("bad edge count '" + std::string(edges) + "'");
  if (nv < 0 || nf < 0) sc.fail("negative vertex or face count");
  if (nv > INT_MAX / 4 || nf > INT_MAX / 4) sc.fail("vertex or face count too large");
  // A lying header must not make us reserve gigabytes: every vertex needs at least two bytes
  // per number, every face at least "3 0 1 2".
  const int numbers_per_vertex =
      3 + (h.homogeneous ? 1 : 0) + (h.normal ? 3 : 0) + (h.color ? 3 : 0) + (h.st ? 2 : 0);
  const double need = static_cast<double>(nv) * 2.0 * numbers_per_vertex +
                      static_cast<double>(nf) * 8.0;
  if (need > static_cast<double>(sc.remaining()) + 2.0) {
    sc.fail("header claims " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
            " faces, but only " + std::to_string(sc.remaining()) +
            " bytes follow (truncated file or wrong counts)");
  }
  sc.next_line();

  PolygonSoup s;
  s.text_positions = true;
  s.text = data;
  s.V.reserve(static_cast<std::size_t>(nv) * 3);
  if (h.color) s.VC.reserve(static_cast<std::size_t>(nv) * 4);
  s.uv_per_vertex = h.st;
  s.n_per_vertex = h.normal;
  int extra_values_lines = 0;
  int colormap_entries = 0;
  std::string_view tok[8];
  for (std::int64_t i = 0; i < nv; ++i) {
    sc.skip_all();
    if (sc.eof()) {
      sc.fail("premature end of file: " + std::to_string(i) + " of " + std::to_string(nv) +
              " vertices");
    }
    const std::size_t at = sc.offset();
    double x = sc.number("vertex coordinate");
    double y = sc.number("vertex coordinate");
    double z = sc.number("vertex coordinate");
    if (h.homogeneous) {
      const double w = sc.number("homogeneous coordinate w");
      x /= w;
      y /= w;
      z /= w;
    }
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      sc.fail_invalid_at(at, "vertex " + std::to_string(i) + " has a non-finite coordinate");
    }
    s.V.insert(s.V.end(), {x, y, z});
    if (h.normal) {
      const double nx = sc.number("normal"), ny = sc.number("normal"), nz = sc.number("normal");
      s.N.insert(s.N.end(), {nx, ny, nz});
    }
    int n = 0;
    for (std::string_view t = sc.token_inline(); !t.empty(); t = sc.token_inline()) {
      if (n == 8) sc.fail_at(at, "too many values on a vertex line");
      tok[n++] = t;
    }
    const int n_st = h.st ? 2 : 0;
    if (h.color) {
      const int nc = n - n_st;
      double c[4];
      if (nc == 3 || nc == 4) {
        parse_color(sc, at, tok, nc, c);
        s.VC.insert(s.VC.end(), c, c + 4);
        ++s.vc_count;
      } else if (nc == 1) {
        ++colormap_entries;  // an index into Geomview's colour map, which we do not have
        s.VC.insert(s.VC.end(), {1.0, 1.0, 1.0, 1.0});
      } else {
        sc.fail_at(at, "COFF vertex needs 3 or 4 colour values after x y z, found " +
                           std::to_string(std::max(nc, 0)));
      }
    } else if (n > n_st) {
      ++extra_values_lines;
    }
    if (h.st) {
      if (n < 2) sc.fail_at(at, "STOFF vertex needs s t after the other values");
      double st[2];
      for (int k = 0; k < 2; ++k) {
        if (!parse_double(tok[n - 2 + k], st[k])) sc.fail_at(at, "bad texture coordinate");
      }
      s.UV.insert(s.UV.end(), {st[0], st[1]});
    }
    sc.next_line();
  }

  s.corner_v.reserve(static_cast<std::size_t>(nf) * 3);
  s.face_start.reserve(static_cast<std::size_t>(nf) + 1);
  s.face_pos.reserve(static_cast<std::size_t>(nf));
  int face_colormap_entries = 0;
  for (std::int64_t f = 0; f < nf; ++f) {
    sc.skip_all();
    if (sc.eof()) {
      sc.fail("premature end of file: " + std::to_string(f) + " of " + std::to_string(nf) +
              " faces");
    }
    const std::size_t at = sc.offset();
    const std::int64_t k = sc.integer("number of face vertices");
    if (k < 3) sc.fail_at(at, "face with " + std::to_string(k) + " vertices");
    if (static_cast<std::size_t>(k) > sc.remaining() / 2 + 1) {
      sc.fail_at(at, "face claims " + std::to_string(k) + " vertices, more than the file holds");
    }
    for (std::int64_t j = 0; j < k; ++j) {
      const std::int64_t idx = sc.integer("vertex index");
      if (idx < 0 || idx >= nv) {
        sc.fail_invalid_at(at, "vertex index " + std::to_string(idx) + " out of range (0.." +
                                   std::to_string(nv - 1) + ")");
      }
      s.corner_v.push_back(static_cast<int>(idx));
    }
    s.face_start.push_back(static_cast<int>(s.corner_v.size()));
    s.face_pos.push_back(at);
    int n = 0;
    for (std::string_view t = sc.token_inline(); !t.empty(); t = sc.token_inline()) {
      if (n == 8) sc.fail_at(at, "too many values after the face indices");
      tok[n++] = t;
    }
    double c[4] = {1.0, 1.0, 1.0, 1.0};
    if (n == 3 || n == 4) {
      parse_color(sc, at, tok, n, c);
      ++s.fc_count;
    } else if (n == 1) {
      ++face_colormap_entries;
    } else if (n != 0) {
      sc.fail_at(at, "unexpected " + std::to_string(n) +
                         " values after the face indices (expected a colour: 3 or 4 values)");
    }
    if (s.fc_count > 0 && s.FC.empty()) s.FC.assign(static_cast<std::size_t>(f) * 4, 1.0);
    if (s.fc_count > 0) s.FC.insert(s.FC.end(), c, c + 4);
    sc.next_line();
  }
  sc.skip_all();
  if (!sc.eof()) report.warnings.push_back("data after the last face ignored");
  if (extra_values_lines > 0) {
    report.warnings.push_back(std::to_string(extra_values_lines) +
                              " vertex lines with extra values (ignored; header says " +
                              std::string(first) + ")");
  }
  if (colormap_entries + face_colormap_entries > 0) {
    report.warnings.push_back("colour-map indices ignored (" +
                              std::to_string(colormap_entries + face_colormap_entries) +
                              " entries)");
  }
  if (s.vc_count == 0) s.VC.clear();
  return finish_mesh(std::move(s), path, options, report);
}

std::string format_off(const SurfaceMesh& m, const MeshWriteOptions& o,
                       std::vector<std::string>& warnings) {
  const PerVertexAttributes a = per_vertex_attributes(m, "OFF", warnings);
  const std::vector<double>& N = a.N;
  const std::vector<double>& UV = a.UV;
  const bool vc = a.vc, fc = a.fc, vc8 = a.vc8, fc8 = a.fc8;

  std::string out;
  out.reserve(static_cast<std::size_t>(m.num_vertices()) * 40 +
              static_cast<std::size_t>(m.num_faces()) * 20);
  if (!UV.empty()) out += "ST";
  if (vc) out += "C";
  if (!N.empty()) out += "N";
  out += "OFF\n";
  append_int(out, m.num_vertices());
  out += ' ';
  append_int(out, m.num_faces());
  out += " 0\n";
  for (int i = 0; i < m.num_vertices(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    append_double(out, m.V(i, 0), o.precision);
    out += ' ';
    append_double(out, m.V(i, 1), o.precision);
    out += ' ';
    append_double(out, m.V(i, 2), o.precision);
    if (!N.empty()) {
      for (std::size_t k = 0; k < 3; ++k) {
        out += ' ';
        append_double(out, N[3 * ui + k], o.precision);
      }
    }
    if (vc) append_color(out, m.VC, i, vc8, o.precision);
    if (!UV.empty()) {
      for (std::size_t k = 0; k < 2; ++k) {
        out += ' ';
        append_double(out, UV[2 * ui + k], o.precision);
      }
    }
    out += '\n';
  }
  for (int f = 0; f < m.num_faces(); ++f) {
    out += '3';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      append_int(out, m.F(f, k));
    }
    if (fc) append_color(out, m.FC, f, fc8, o.precision);
    out += '\n';
  }
  return out;
}

}  // namespace skelsym::io_detail
