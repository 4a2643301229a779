// Wavefront OBJ: v [rgb], vt, vn, f (all four reference forms, negative indices, polygons),
// mtllib/usemtl. Free-form geometry, lines and points are ignored with a warning.

#include <climits>
#include <cmath>
#include <unordered_map>

#include "mesh_io_detail.h"

namespace skelsym::io_detail {
namespace {

// Records of the OBJ specification that carry nothing a triangle mesh keeps.
bool is_ignored_keyword(std::string_view k) {
  static const char* const kIgnored[] = {
      "o", "g", "s", "mg", "vp", "cstype", "deg", "bmat", "step", "curv", "curv2", "surf",
      "parm", "trim", "hole", "scrv", "sp", "end", "con", "bevel", "c_interp", "d_interp",
      "lod", "maplib", "usemap", "shadow_obj", "trace_obj", "ctech", "stech", "call", "csh"};
  for (const char* w : kIgnored) {
    if (k == w) return true;
  }
  return false;
}

bool looks_like_keyword(std::string_view k) {
  if (k.empty() || k.size() > 32) return false;
  const auto alpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); };
  if (!alpha(k.front())) return false;
  for (char c : k) {
    if (!alpha(c) && !(c >= '0' && c <= '9') && c != '_') return false;
  }
  return true;
}

// Blanks "\\\n" and "\\\r\n" in place of joining lines, so byte offsets -- and with them the
// line numbers in messages -- still refer to the original file.
std::string blank_continuations(const std::string& data) {
  std::string out = data;
  for (std::size_t i = 0; i + 1 < out.size(); ++i) {
    if (out[i] != '\\') continue;
    if (out[i + 1] == '\n') {
      out[i] = out[i + 1] = ' ';
    } else if (out[i + 1] == '\r' && i + 2 < out.size() && out[i + 2] == '\n') {
      out[i] = out[i + 1] = out[i + 2] = ' ';
    }
  }
  return out;
}

// One corner "v", "v/vt", "v//vn" or "v/vt/vn"; form = 0, 1, 2, 3 in that order.
bool parse_corner(std::string_view t, std::int64_t idx[3], int& form) {
  std::string_view parts[3];
  int n = 0;
  std::size_t start = 0;
  while (true) {
    const std::size_t slash = t.find('/', start);
    if (n == 3) return false;
    parts[n++] = t.substr(start, slash == std::string_view::npos ? slash : slash - start);
    if (slash == std::string_view::npos) break;
    start = slash + 1;
  }
  if (!parse_int64(parts[0], idx[0])) return false;
  if (n == 1) {
    form = 0;
    return true;
  }
  const bool has_t = !parts[1].empty();
  const bool has_n = n == 3 && !parts[2].empty();
  if (has_t && !parse_int64(parts[1], idx[1])) return false;
  if (has_n && !parse_int64(parts[2], idx[2])) return false;
  if (n == 2 && !has_t) return false;  // "1/" is malformed
  if (n == 3 && !has_n) return false;  // "1/2/" is malformed
  form = has_t ? (has_n ? 3 : 1) : 2;
  return true;
}

}  // namespace

SurfaceMesh read_obj(const std::string& path, const MeshReadOptions& options,
                     MeshReadReport& report) {
  const std::string data = read_file_bytes(path);
  reject_binary_text(path, data);
  std::string blanked;
  std::string_view text = data;
  if (data.find('\\') != std::string::npos) {
    blanked = blank_continuations(data);
    text = blanked;
  }
  Scanner sc(path, text, true);
  sc.set_line_source(data);

  PolygonSoup s;
  s.index_base = 1;
  s.text_positions = true;
  s.text = data;
  std::unordered_map<std::string, int> material_index;
  int current_material = -1;
  bool any_usemtl = false;
  bool any_uv_face = false, any_n_face = false;
  int ignored_lines_points = 0;
  int unknown_records = 0;
  std::size_t first_unknown = 0;
  std::string first_unknown_name;

  // OBJ relative indices count back from the last element defined so far.
  auto resolve = [&](std::int64_t idx, int defined, const char* what, std::size_t at) -> int {
    if (idx > 0) {
      if (idx > INT_MAX) sc.fail_invalid_at(at, std::string(what) + " index out of range");
      return static_cast<int>(idx - 1);
    }
    if (idx < 0) {
      if (-idx > defined) {
        sc.fail_invalid_at(at, "relative " + std::string(what) + " index " + std::to_string(idx) +
                                   " out of range (only " + std::to_string(defined) +
                                   " defined so far)");
      }
      return static_cast<int>(defined + idx);
    }
    sc.fail_invalid_at(at, std::string(what) + " index 0 (OBJ indices start at 1)");
  };

  double vals[8];
  while (!sc.eof()) {
    const std::size_t at = (sc.skip_inline(), sc.offset());
    const std::string_view kw = sc.token_inline();
    if (kw.empty()) {
      sc.next_line();
      continue;
    }
    if (kw == "v" || kw == "vt" || kw == "vn") {
      int k = 0;
      for (std::string_view t = sc.token_inline(); !t.empty(); t = sc.token_inline()) {
        if (k == 8) sc.fail_at(at, "too many numbers in a '" + std::string(kw) + "' record");
        if (!parse_double(t, vals[k])) {
          sc.fail_at(at, "bad number '" + std::string(t.substr(0, 40)) + "' in '" +
                             std::string(kw) + "' record");
        }
        if (!std::isfinite(vals[k])) {
          sc.fail_invalid_at(at, "non-finite value '" + std::string(t) + "' in '" +
                                     std::string(kw) + "' record");
        }
        ++k;
      }
      if (kw == "v") {
        // 3: x y z; 4: x y z w (w is for rational curves, ignored); 6/7: x y z r g b [a].
        if (k != 3 && k != 4 && k != 6 && k != 7) {
          sc.fail_at(at, "'v' record with " + std::to_string(k) +
                             " numbers (expected x y z [w] or x y z r g b)");
        }
        s.V.insert(s.V.end(), {vals[0], vals[1], vals[2]});
        if (k >= 6) {
          s.VC.insert(s.VC.end(), {vals[3], vals[4], vals[5], k == 7 ? vals[6] : 1.0});
          ++s.vc_count;
        } else {
          s.VC.insert(s.VC.end(), {1.0, 1.0, 1.0, 1.0});
        }
      } else if (kw == "vt") {
        if (k < 1 || k > 3) sc.fail_at(at, "'vt' record with " + std::to_string(k) + " numbers");
        s.UV.insert(s.UV.end(), {vals[0], k >= 2 ? vals[1] : 0.0});
      } else {
        if (k != 3) sc.fail_at(at, "'vn' record with " + std::to_string(k) + " numbers");
        s.N.insert(s.N.end(), {vals[0], vals[1], vals[2]});
      }
    } else if (kw == "f" || kw == "fo") {
      const int nv = s.num_vertices();
      const int nuv = static_cast<int>(s.UV.size() / 2);
      const int nn = static_cast<int>(s.N.size() / 3);
      int form = -1;
      int count = 0;
      for (std::string_view t = sc.token_inline(); !t.empty(); t = sc.token_inline()) {
        std::int64_t idx[3] = {0, 0, 0};
        int f = 0;
        if (!parse_corner(t, idx, f)) {
          sc.fail_at(at, "bad face corner '" + std::string(t.substr(0, 40)) +
                             "' (expected v, v/vt, v//vn or v/vt/vn)");
        }
        if (form >= 0 && f != form) {
          sc.fail_at(at, "face mixes corner forms (e.g. 'v/vt' and 'v//vn')");
        }
        form = f;
        s.corner_v.push_back(resolve(idx[0], nv, "vertex", at));
        s.corner_uv.push_back(form == 1 || form == 3 ? resolve(idx[1], nuv, "texture", at) : -1);
        s.corner_n.push_back(form >= 2 ? resolve(idx[2], nn, "normal", at) : -1);
        ++count;
      }
      if (count < 3) sc.fail_at(at, "face with " + std::to_string(count) + " vertices");
      s.face_start.push_back(static_cast<int>(s.corner_v.size()));
      s.face_pos.push_back(at);
      const bool has_uv = form == 1 || form == 3;
      const bool has_n = form >= 2;
      any_uv_face = any_uv_face || has_uv;
      any_n_face = any_n_face || has_n;
      s.face_has_uv.push_back(has_uv ? 1 : 0);
      s.face_has_n.push_back(has_n ? 1 : 0);
      s.face_material.push_back(current_material);
    } else if (kw == "mtllib") {
      const std::string name(sc.rest_of_line());
      if (s.material_library.empty()) {
        s.material_library = name;
      } else if (name != s.material_library) {
        report.warnings.push_back("line " + std::to_string(line_of(data, at)) +
                                  ": second mtllib '" + name + "' ignored (kept '" +
                                  s.material_library + "')");
      }
      continue;  // rest_of_line() already moved to the next line
    } else if (kw == "usemtl") {
      const std::string name(sc.rest_of_line());
      any_usemtl = true;
      if (name.empty()) {
        current_material = -1;  // how write_mesh() marks faces without a material
      } else {
        const auto it = material_index.find(name);
        if (it != material_index.end()) {
          current_material = it->second;
        } else {
          current_material = static_cast<int>(s.materials.size());
          material_index.emplace(name, current_material);
          s.materials.push_back(name);
        }
      }
      continue;
    } else if (kw == "l" || kw == "p") {
      ++ignored_lines_points;
    } else if (!is_ignored_keyword(kw)) {
      if (!looks_like_keyword(kw)) {
        sc.fail_at(at, "not an OBJ record: '" + std::string(kw.substr(0, 20)) + "'");
      }
      if (unknown_records++ == 0) {
        first_unknown = at;
        first_unknown_name = std::string(kw);
      }
    }
    sc.next_line();
  }

  // A text file without a single vertex but with unknown records is not an OBJ file at all.
  if (s.V.empty() && unknown_records > 0) {
    throw_io(path, "not an OBJ file (line " + std::to_string(line_of(data, first_unknown)) +
                       ": unknown record '" + first_unknown_name + "')");
  }
  if (unknown_records > 0) {
    report.warnings.push_back(std::to_string(unknown_records) +
                              " unknown records ignored (first: '" + first_unknown_name +
                              "' at line " + std::to_string(line_of(data, first_unknown)) + ")");
  }
  if (ignored_lines_points > 0) {
    report.warnings.push_back(std::to_string(ignored_lines_points) +
                              " line/point elements ('l', 'p') ignored");
  }
  if (!any_uv_face) {
    s.corner_uv.clear();
    s.face_has_uv.clear();
  }
  if (!any_n_face) {
    s.corner_n.clear();
    s.face_has_n.clear();
  }
  if (s.vc_count == 0) s.VC.clear();
  if (!any_usemtl) s.face_material.clear();
  return finish_mesh(std::move(s), path, options, report);
}

std::string format_obj(const SurfaceMesh& m, const MeshWriteOptions& o,
                       std::vector<std::string>& warnings) {
  std::string out;
  out.reserve(static_cast<std::size_t>(m.num_vertices()) * 40 +
              static_cast<std::size_t>(m.num_faces()) * 30);
  out += "# skelsym OBJ\n";
  if (!m.material_library.empty()) out += "mtllib " + m.material_library + "\n";
  const bool vc = m.has_vertex_colors();
  if (vc && !(m.VC.col(3).array() == 1.0).all()) {
    warnings.push_back("OBJ vertex colours have no alpha; alpha not written");
  }
  if (m.has_face_colors()) warnings.push_back("OBJ has no face colours; face colours not written");
  for (int i = 0; i < m.num_vertices(); ++i) {
    out += "v ";
    append_double(out, m.V(i, 0), o.precision);
    out += ' ';
    append_double(out, m.V(i, 1), o.precision);
    out += ' ';
    append_double(out, m.V(i, 2), o.precision);
    if (vc) {
      for (int k = 0; k < 3; ++k) {
        out += ' ';
        append_double(out, m.VC(i, k), o.precision);
      }
    }
    out += '\n';
  }
  const bool uv = m.has_uv();
  const bool n = m.has_normals();
  if (uv) {
    for (Eigen::Index i = 0; i < m.UV.rows(); ++i) {
      out += "vt ";
      append_double(out, m.UV(i, 0), o.precision);
      out += ' ';
      append_double(out, m.UV(i, 1), o.precision);
      out += '\n';
    }
  }
  if (n) {
    for (Eigen::Index i = 0; i < m.N.rows(); ++i) {
      out += "vn ";
      append_double(out, m.N(i, 0), o.precision);
      out += ' ';
      append_double(out, m.N(i, 1), o.precision);
      out += ' ';
      append_double(out, m.N(i, 2), o.precision);
      out += '\n';
    }
  }
  const bool materials = !m.face_material.empty();
  int current = -1;
  for (int f = 0; f < m.num_faces(); ++f) {
    if (materials && m.face_material[static_cast<std::size_t>(f)] != current) {
      current = m.face_material[static_cast<std::size_t>(f)];
      // A bare "usemtl" marks faces without a material after faces with one.
      out += current >= 0 ? "usemtl " + m.materials[static_cast<std::size_t>(current)] + "\n"
                          : std::string("usemtl\n");
    }
    out += 'f';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      append_int(out, m.F(f, k) + 1);
      if (uv || n) {
        out += '/';
        if (uv) append_int(out, m.FUV(f, k) + 1);
        if (n) {
          out += '/';
          append_int(out, m.FN(f, k) + 1);
        }
      }
    }
    out += '\n';
  }
  return out;
}

}  // namespace skelsym::io_detail
