// Format dispatch, validation, and the machinery the per-format files share.

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>

#include "mesh_io_detail.h"
#include "skelsym/io/atomic_file.h"

namespace skelsym {
namespace io_detail {

// ---------------------------------------------------------------------------------------------
// Errors and files

void throw_io(const std::string& path, const std::string& reason) {
  throw IoError(path + ": " + reason);
}

void throw_invalid(const std::string& path, const std::string& reason) {
  throw InvalidInput(path + ": " + reason);
}

std::string read_file_bytes(const std::string& path) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(st)) throw_io(path, "no such file");
  if (std::filesystem::is_directory(st)) throw_io(path, "is a directory, not a mesh file");

  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) throw_io(path, std::string("cannot open (") + std::strerror(errno) + ")");
  std::string data;
  // One read into a buffer of the file's size (growing a string chunk by chunk costs more
  // than the parsing); then chunks, in case the file grew or the size was unknown.
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > 0) {
    data.resize(static_cast<std::size_t>(size));
    data.resize(std::fread(data.data(), 1, data.size(), f));
  }
  char chunk[1 << 16];
  std::size_t got = 0;
  while ((got = std::fread(chunk, 1, sizeof chunk, f)) > 0) data.append(chunk, got);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) throw_io(path, "read error");
  if (data.empty()) throw_io(path, "empty file");
  return data;
}

int line_of(std::string_view text, std::size_t offset) {
  offset = std::min(offset, text.size());
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + offset, '\n'));
}

void reject_binary_text(const std::string& path, std::string_view text) {
  const void* nul = std::memchr(text.data(), '\0', text.size());
  if (nul != nullptr) {
    const auto off = static_cast<std::size_t>(static_cast<const char*>(nul) - text.data());
    throw_io(path, "line " + std::to_string(line_of(text, off)) +
                       ": binary data (NUL byte) in a text format; not a valid file");
  }
}

// ---------------------------------------------------------------------------------------------
// Numbers

bool parse_double(std::string_view t, double& out) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  if (t.empty()) return false;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), out);
  if (r.ec == std::errc::result_out_of_range) {
    // from_chars leaves `out` unset on overflow; strtod semantics (±inf, or 0 on underflow)
    // are what a file writer meant. Infinity is then rejected as a non-finite coordinate.
    out = std::strtod(std::string(t).c_str(), nullptr);
    return true;
  }
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

bool parse_int64(std::string_view t, std::int64_t& out) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  if (t.empty()) return false;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), out);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

bool is_integer_token(std::string_view t) {
  if (!t.empty() && (t.front() == '+' || t.front() == '-')) t.remove_prefix(1);
  if (t.empty()) return false;
  return std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; });
}

void append_double(std::string& out, double v, int precision) {
  char buf[64];
  const auto r = precision > 0
                     ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general,
                                     std::min(precision, 40))
                     : std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void append_float_token(std::string& out, double v, int precision) {
  const std::size_t start = out.size();
  append_double(out, v, precision);
  if (out.find_first_of(".eEn", start) == std::string::npos) out += ".0";
}

void append_int(std::string& out, std::int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

// ---------------------------------------------------------------------------------------------
// Scanner

namespace {
inline bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}
}  // namespace

bool Scanner::skip_inline() {
  while (p_ < end_ && is_blank(*p_)) ++p_;
  if (comments_ && p_ < end_ && *p_ == '#') {
    const void* nl = std::memchr(p_, '\n', static_cast<std::size_t>(end_ - p_));
    p_ = nl ? static_cast<const char*>(nl) : end_;
  }
  return p_ >= end_ || *p_ == '\n';
}

void Scanner::skip_all() {
  while (true) {
    skip_inline();
    if (p_ < end_ && *p_ == '\n') {
      ++p_;
      continue;
    }
    return;
  }
}

void Scanner::next_line() {
  const void* nl = std::memchr(p_, '\n', static_cast<std::size_t>(end_ - p_));
  p_ = nl ? static_cast<const char*>(nl) + 1 : end_;
}

std::string_view Scanner::token_inline() {
  if (skip_inline()) return {};
  const char* s = p_;
  while (p_ < end_ && !is_blank(*p_) && *p_ != '\n' && !(comments_ && *p_ == '#')) ++p_;
  return {s, static_cast<std::size_t>(p_ - s)};
}

std::string_view Scanner::token() {
  skip_all();
  return token_inline();
}

std::string_view Scanner::rest_of_line() {
  skip_inline();
  const char* s = p_;
  const char* e = s;
  while (e < end_ && *e != '\n' && !(comments_ && *e == '#')) ++e;
  const char* stop = e;
  while (stop > s && is_blank(stop[-1])) --stop;
  p_ = e;
  next_line();
  return {s, static_cast<std::size_t>(stop - s)};
}

double Scanner::number(const char* what) {
  const std::size_t at = (skip_all(), offset());
  const std::string_view t = token_inline();
  if (t.empty()) fail_at(at, std::string("unexpected end of file, expected ") + what);
  double v = 0;
  if (!parse_double(t, v)) fail_at(at, "expected " + std::string(what) + ", got '" +
                                           std::string(t.substr(0, 40)) + "'");
  return v;
}

std::int64_t Scanner::integer(const char* what) {
  const std::size_t at = (skip_all(), offset());
  const std::string_view t = token_inline();
  if (t.empty()) fail_at(at, std::string("unexpected end of file, expected ") + what);
  std::int64_t v = 0;
  if (!parse_int64(t, v)) fail_at(at, "expected " + std::string(what) + " (an integer), got '" +
                                          std::string(t.substr(0, 40)) + "'");
  return v;
}

void Scanner::fail(const std::string& reason) const { fail_at(offset(), reason); }

void Scanner::fail_at(std::size_t off, const std::string& reason) const {
  throw_io(path_, "line " + std::to_string(line_of(lines_, off)) + ": " + reason);
}

void Scanner::fail_invalid(const std::string& reason) const { fail_invalid_at(offset(), reason); }

void Scanner::fail_invalid_at(std::size_t off, const std::string& reason) const {
  throw_invalid(path_, "line " + std::to_string(line_of(lines_, off)) + ": " + reason);
}

// ---------------------------------------------------------------------------------------------
// Triangulation

namespace {

double cross2(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

bool inside_or_on(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  return cross2(a, b, p) >= 0 && cross2(b, c, p) >= 0 && cross2(c, a, p) >= 0;
}

void fan(int n, std::vector<int>& out) {
  for (int i = 1; i + 1 < n; ++i) out.insert(out.end(), {0, i, i + 1});
}

}  // namespace

void triangulate_polygon(const std::vector<Vec3>& corners, std::vector<int>& out) {
  const int n = static_cast<int>(corners.size());
  // Ear clipping is quadratic or worse; a huge polygon (rare, usually a cap) gets a fan so a
  // hostile file cannot stall the reader.
  constexpr int kMaxEarClipping = 256;
  Vec3 normal = Vec3::Zero();  // Newell's normal: robust for non-planar polygons
  for (int i = 0; i < n; ++i) {
    const Vec3& a = corners[static_cast<std::size_t>(i)];
    const Vec3& b = corners[static_cast<std::size_t>((i + 1) % n)];
    normal += Vec3((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()),
                   (a.x() - b.x()) * (a.y() + b.y()));
  }
  if (n > kMaxEarClipping || !(normal.norm() > 0) || !std::isfinite(normal.norm())) {
    fan(n, out);
    return;
  }
  // Project by dropping the dominant axis, with the axis order chosen so the polygon is
  // counter-clockwise in 2D.
  int axis = 0;
  normal.cwiseAbs().maxCoeff(&axis);
  const int u = (axis + 1) % 3;
  const int v = (axis + 2) % 3;
  const bool flip = normal[axis] < 0;
  std::vector<Vec2> p(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const Vec3& c = corners[static_cast<std::size_t>(i)];
    p[static_cast<std::size_t>(i)] = flip ? Vec2(c[v], c[u]) : Vec2(c[u], c[v]);
  }

  std::vector<int> ring(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) ring[static_cast<std::size_t>(i)] = i;
  // Trying corner 1 first (then 2, ...) makes a convex polygon come out as the fan from
  // corner 0, the triangulation most tools produce.
  while (ring.size() > 3) {
    const int m = static_cast<int>(ring.size());
    int ear = -1;
    for (int k = 1; k <= m && ear < 0; ++k) {
      const int i = k % m;
      const int a = ring[static_cast<std::size_t>((i + m - 1) % m)];
      const int b = ring[static_cast<std::size_t>(i)];
      const int c = ring[static_cast<std::size_t>((i + 1) % m)];
      const auto& pa = p[static_cast<std::size_t>(a)];
      const auto& pb = p[static_cast<std::size_t>(b)];
      const auto& pc = p[static_cast<std::size_t>(c)];
      if (cross2(pa, pb, pc) <= 0) continue;  // reflex or flat corner
      bool empty = true;
      for (int j = 0; j < m && empty; ++j) {
        const int q = ring[static_cast<std::size_t>(j)];
        if (q == a || q == b || q == c) continue;
        const auto& pq = p[static_cast<std::size_t>(q)];
        if (pq == pa || pq == pb || pq == pc) continue;
        if (inside_or_on(pq, pa, pb, pc)) empty = false;
      }
      if (empty) ear = i;
    }
    if (ear < 0) ear = 1 % m;  // self-intersecting or flat: clip anyway, always progresses
    const int a = ring[static_cast<std::size_t>((ear + m - 1) % m)];
    const int b = ring[static_cast<std::size_t>(ear)];
    const int c = ring[static_cast<std::size_t>((ear + 1) % m)];
    out.insert(out.end(), {a, b, c});
    ring.erase(ring.begin() + ear);
  }
  out.insert(out.end(), {ring[0], ring[1], ring[2]});
}

// ---------------------------------------------------------------------------------------------
// finish_mesh

namespace {

std::string where(const PolygonSoup& s, int face) {
  if (s.text_positions && static_cast<std::size_t>(face) < s.face_pos.size()) {
    return "line " + std::to_string(line_of(s.text, s.face_pos[static_cast<std::size_t>(face)]));
  }
  return "face " + std::to_string(face + s.index_base);
}

bool all_finite(const std::vector<double>& a) {
  return std::all_of(a.begin(), a.end(), [](double x) { return std::isfinite(x); });
}

}  // namespace

SurfaceMesh finish_mesh(PolygonSoup&& s, const std::string& path, const MeshReadOptions& options,
                        MeshReadReport& report) {
  const int nv = s.num_vertices();
  const int nf_in = s.num_faces();
  if (nv == 0) throw_invalid(path, "no vertices (empty mesh)");
  for (std::size_t i = 0; i < s.V.size(); ++i) {
    if (!std::isfinite(s.V[i])) {
      throw_invalid(path, "vertex " + std::to_string(static_cast<int>(i / 3) + s.index_base) +
                              " has a non-finite coordinate (" + std::to_string(s.V[i]) + ")");
    }
  }
  const int nuv = static_cast<int>(s.UV.size() / 2);
  const int nn = static_cast<int>(s.N.size() / 3);

  // Corner attributes are kept only if every face has them; otherwise FUV/FN could not be
  // filled without inventing values.
  auto count_flags = [&](const std::vector<std::uint8_t>& f) {
    return static_cast<int>(std::count(f.begin(), f.end(), std::uint8_t{1}));
  };
  bool keep_uv = !s.corner_uv.empty() && count_flags(s.face_has_uv) == nf_in;
  bool keep_n = !s.corner_n.empty() && count_flags(s.face_has_n) == nf_in;
  if (!s.corner_uv.empty() && !keep_uv) {
    report.warnings.push_back("only some faces have texture coordinates; UVs dropped");
  }
  if (!s.corner_n.empty() && !keep_n) {
    report.warnings.push_back("only some faces have normal indices; normals dropped");
  }
  const bool keep_fc = s.fc_count > 0 && s.fc_count == nf_in;
  if (s.fc_count > 0 && !keep_fc) {
    report.warnings.push_back("only " + std::to_string(s.fc_count) + " of " +
                              std::to_string(nf_in) + " faces have a colour; face colours dropped");
  }
  const bool keep_vc = s.vc_count > 0 && s.vc_count == nv;
  if (s.vc_count > 0 && !keep_vc) {
    report.warnings.push_back("only " + std::to_string(s.vc_count) + " of " + std::to_string(nv) +
                              " vertices have a colour; vertex colours dropped");
  }

  // Attribute indices pointing nowhere (e.g. "f 1/1 2/2 3/3" in a file without "vt" lines, as
  // some exporters write) spoil only that attribute: drop it and keep the geometry.
  auto check_attribute = [&](bool& keep, const std::vector<int>& idx, int count, const char* what) {
    if (!keep) return;
    for (std::size_t c = 0; c < idx.size(); ++c) {
      if (idx[c] < 0 || idx[c] >= count) {
        const auto f = static_cast<int>(
            std::upper_bound(s.face_start.begin(), s.face_start.end(), static_cast<int>(c)) -
            s.face_start.begin() - 1);
        report.warnings.push_back(where(s, f) + ": " + what + " index " +
                                  std::to_string(idx[c] + s.index_base) + " out of range (file has " +
                                  std::to_string(count) + "); " + what + "s dropped");
        keep = false;
        return;
      }
    }
  };
  check_attribute(keep_uv, s.corner_uv, nuv, "texture coordinate");
  check_attribute(keep_n, s.corner_n, nn, "normal");

  std::vector<int> F, FUV, FN, src, mat;
  std::vector<double> FC;
  F.reserve(static_cast<std::size_t>(nf_in) * 3);
  std::vector<Vec3> poly;
  std::vector<int> tris;
  bool any_polygon = false;
  for (int f = 0; f < nf_in; ++f) {
    const int b = s.face_start[static_cast<std::size_t>(f)];
    const int e = s.face_start[static_cast<std::size_t>(f) + 1];
    const int n = e - b;
    if (n < 3) throw_io(path, where(s, f) + ": face with " + std::to_string(n) + " vertices");
    for (int c = b; c < e; ++c) {
      const int vi = s.corner_v[static_cast<std::size_t>(c)];
      if (vi < 0 || vi >= nv) {
        throw_invalid(path, where(s, f) + ": vertex index " + std::to_string(vi + s.index_base) +
                                " out of range (" + std::to_string(s.index_base) + ".." +
                                std::to_string(nv - 1 + s.index_base) + ")");
      }
    }
    // A repeated index makes a face degenerate in a way no later step can fix; drop it here.
    bool repeated = false;
    if (n == 3) {
      const int* c = &s.corner_v[static_cast<std::size_t>(b)];
      repeated = c[0] == c[1] || c[1] == c[2] || c[0] == c[2];
    } else {
      std::vector<int> sorted(s.corner_v.begin() + b, s.corner_v.begin() + e);
      std::sort(sorted.begin(), sorted.end());
      repeated = std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end();
    }
    if (repeated) {
      ++report.dropped_degenerate_faces;
      continue;
    }
    tris.clear();
    if (n == 3) {
      tris = {0, 1, 2};
    } else {
      if (!options.triangulate_polygons) {
        throw_invalid(path, where(s, f) + ": face with " + std::to_string(n) +
                                " vertices; triangles only (enable triangulate_polygons)");
      }
      poly.clear();
      for (int c = b; c < e; ++c) {
        const int vi = s.corner_v[static_cast<std::size_t>(c)];
        poly.emplace_back(s.V[3 * static_cast<std::size_t>(vi)],
                          s.V[3 * static_cast<std::size_t>(vi) + 1],
                          s.V[3 * static_cast<std::size_t>(vi) + 2]);
      }
      triangulate_polygon(poly, tris);
      ++report.triangulated_polygons;
      any_polygon = true;
    }
    for (std::size_t t = 0; t < tris.size(); t += 3) {
      for (int k = 0; k < 3; ++k) {
        const auto c = static_cast<std::size_t>(b + tris[t + static_cast<std::size_t>(k)]);
        F.push_back(s.corner_v[c]);
        if (keep_uv) FUV.push_back(s.corner_uv[c]);
        if (keep_n) FN.push_back(s.corner_n[c]);
      }
      src.push_back(f);
      if (!s.face_material.empty()) mat.push_back(s.face_material[static_cast<std::size_t>(f)]);
      if (keep_fc) {
        FC.insert(FC.end(), s.FC.begin() + 4 * f, s.FC.begin() + 4 * f + 4);
      }
    }
  }
  if (report.dropped_degenerate_faces > 0) {
    report.warnings.push_back("dropped " + std::to_string(report.dropped_degenerate_faces) +
                              " degenerate faces (repeated vertex index)");
  }
  const int nf = static_cast<int>(F.size() / 3);
  if (nf == 0 && options.require_faces) {
    if (nf_in == 0) throw_invalid(path, "no faces (empty mesh or point set)");
    throw_invalid(path, "no faces left after dropping " +
                            std::to_string(report.dropped_degenerate_faces) + " degenerate faces");
  }

  SurfaceMesh m;
  m.V = Eigen::Map<const MatX3d>(s.V.data(), nv, 3);
  m.F = Eigen::Map<const MatX3i>(F.data(), nf, 3);
  if (s.uv_per_vertex) {
    m.UV = Eigen::Map<const MatX2d>(s.UV.data(), nuv, 2);
    m.FUV = m.F;
  } else if (keep_uv) {
    m.UV = Eigen::Map<const MatX2d>(s.UV.data(), nuv, 2);
    m.FUV = Eigen::Map<const MatX3i>(FUV.data(), nf, 3);
  }
  if (s.n_per_vertex) {
    m.N = Eigen::Map<const MatX3d>(s.N.data(), nn, 3);
    m.FN = m.F;
  } else if (keep_n) {
    m.N = Eigen::Map<const MatX3d>(s.N.data(), nn, 3);
    m.FN = Eigen::Map<const MatX3i>(FN.data(), nf, 3);
  }
  if (keep_vc) m.VC = Eigen::Map<const MatX4d>(s.VC.data(), nv, 4);
  if (keep_fc) m.FC = Eigen::Map<const MatX4d>(FC.data(), nf, 4);
  if (any_polygon) m.face_source = std::move(src);
  if (!s.face_material.empty()) {
    m.face_material = std::move(mat);
    m.materials = std::move(s.materials);
  }
  m.material_library = std::move(s.material_library);
  if (!all_finite(s.UV)) throw_invalid(path, "non-finite texture coordinate");
  if (!all_finite(s.N)) throw_invalid(path, "non-finite normal");
  if (nf == 0) {
    // A point set: validate_mesh() insists on faces, so check the remaining tables here.
    if (keep_vc && !all_finite(s.VC)) throw_invalid(path, "non-finite vertex colour");
    return m;
  }
  validate_mesh(m, path);
  return m;
}

// ---------------------------------------------------------------------------------------------
// Writers' helpers

std::vector<double> per_vertex_attribute(const SurfaceMesh& mesh, bool normals,
                                         std::vector<std::string>& warnings) {
  const bool has = normals ? mesh.has_normals() : mesh.has_uv();
  if (!has) return {};
  const int dim = normals ? 3 : 2;
  const MatX3i& FA = normals ? mesh.FN : mesh.FUV;
  const int nv = mesh.num_vertices();
  std::vector<double> out(static_cast<std::size_t>(nv) * static_cast<std::size_t>(dim), 0.0);
  std::vector<int> chosen(static_cast<std::size_t>(nv), -1);
  bool seams = false;
  auto value = [&](int idx, int k) {
    return normals ? mesh.N(idx, k) : mesh.UV(idx, k);
  };
  // Vertices no face uses keep their own row when the table is per vertex (OFF/PLY input).
  const bool table_per_vertex = (normals ? mesh.N.rows() : mesh.UV.rows()) == nv;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.F(f, k);
      const int a = FA(f, k);
      int& c = chosen[static_cast<std::size_t>(v)];
      if (c < 0) {
        c = a;
      } else if (c != a) {
        for (int d = 0; d < dim; ++d) seams = seams || value(c, d) != value(a, d);
      }
    }
  }
  for (int v = 0; v < nv; ++v) {
    int a = chosen[static_cast<std::size_t>(v)];
    if (a < 0 && table_per_vertex) a = v;
    if (a < 0) continue;
    for (int d = 0; d < dim; ++d) {
      out[static_cast<std::size_t>(v) * static_cast<std::size_t>(dim) +
          static_cast<std::size_t>(d)] = value(a, d);
    }
  }
  if (seams) {
    warnings.push_back(std::string(normals ? "normals" : "texture coordinates") +
                       " differ between corners of one vertex (seams); written per vertex, "
                       "first corner wins");
  }
  return out;
}

bool colors_are_8bit(const MatX4d& C) {
  for (Eigen::Index i = 0; i < C.size(); ++i) {
    const double c = C.data()[i];
    const double k = std::round(c * 255.0);
    if (!(k >= 0 && k <= 255) || k / 255.0 != c) return false;
  }
  return true;
}

PerVertexAttributes per_vertex_attributes(const SurfaceMesh& mesh, const char* format,
                                          std::vector<std::string>& warnings) {
  PerVertexAttributes a;
  a.N = per_vertex_attribute(mesh, true, warnings);
  a.UV = per_vertex_attribute(mesh, false, warnings);
  a.vc = mesh.has_vertex_colors();
  a.fc = mesh.has_face_colors();
  // 8-bit colours when exact (what most viewers expect), doubles otherwise (round trip).
  a.vc8 = a.vc && colors_are_8bit(mesh.VC);
  a.fc8 = a.fc && colors_are_8bit(mesh.FC);
  if (!mesh.materials.empty())
    warnings.push_back(std::string(format) + " has no materials; materials not written");
  return a;
}

}  // namespace io_detail

// ---------------------------------------------------------------------------------------------
// Public API

MeshFormat mesh_format_from_path(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".obj") return MeshFormat::Obj;
  if (ext == ".off") return MeshFormat::Off;
  if (ext == ".ply") return MeshFormat::Ply;
  if (ext == ".stl") return MeshFormat::Stl;
  if (ext == ".mesh") return MeshFormat::Medit;
  const std::string shown = std::filesystem::path(path).extension().string();
  throw IoError(path + ": unknown mesh format " +
                (shown.empty() ? std::string("(no file extension)") : "'" + shown + "'") +
                " (expected .obj, .off, .ply, .stl, .mesh)");
}

SurfaceMesh read_mesh(const std::string& path, const MeshReadOptions& options,
                      MeshReadReport* report) {
  MeshReadReport local;
  MeshReadReport& r = report ? *report : local;
  r = MeshReadReport{};
  switch (mesh_format_from_path(path)) {
    case MeshFormat::Obj: return io_detail::read_obj(path, options, r);
    case MeshFormat::Off: return io_detail::read_off(path, options, r);
    case MeshFormat::Ply: return io_detail::read_ply(path, options, r);
    case MeshFormat::Stl: return io_detail::read_stl(path, options, r);
    case MeshFormat::Medit: return io_detail::read_medit(path, options, r);
  }
  throw IoError(path + ": unknown mesh format");
}

void write_mesh(const std::string& path, const SurfaceMesh& mesh, const MeshWriteOptions& options,
                MeshWriteReport* report) {
  const MeshFormat format = mesh_format_from_path(path);
  if (format == MeshFormat::Medit) {
    throw IoError(path + ": writing MEDIT .mesh is not supported (read only); use .off or .ply");
  }
  validate_mesh(mesh, path);
  if (format == MeshFormat::Stl && options.binary) {
    // Binary STL stores floats: a coordinate beyond float range would become inf and the file
    // unreadable.
    const double limit = static_cast<double>(std::numeric_limits<float>::max());
    if ((mesh.V.array().abs() > limit).any()) {
      throw InvalidInput(path + ": coordinates beyond 32-bit float range cannot be stored in "
                                "binary STL (write ASCII STL, PLY or OFF)");
    }
  }
  MeshWriteReport local;
  MeshWriteReport& r = report ? *report : local;
  r.warnings.clear();
  std::string content;
  switch (format) {
    case MeshFormat::Obj: content = io_detail::format_obj(mesh, options, r.warnings); break;
    case MeshFormat::Off: content = io_detail::format_off(mesh, options, r.warnings); break;
    case MeshFormat::Ply: content = io_detail::format_ply(mesh, options, r.warnings); break;
    case MeshFormat::Stl: content = io_detail::format_stl(mesh, options, r.warnings); break;
    case MeshFormat::Medit: break;
  }
  // Text formats are written in binary mode too: "\n" line endings on every platform keep the
  // output byte-identical everywhere.
  write_file_atomically(path, [&](std::ostream& os) {
    os.write(content.data(), static_cast<std::streamsize>(content.size()));
  }, true);
}

void validate_mesh(const SurfaceMesh& m, const std::string& name) {
  auto fail = [&](const std::string& why) { throw InvalidInput(name + ": " + why); };
  const Eigen::Index nv = m.V.rows();
  const Eigen::Index nf = m.F.rows();
  if (nv == 0) fail("no vertices (empty mesh)");
  if (nf == 0) fail("no faces (empty mesh or point set)");
  for (Eigen::Index i = 0; i < nv; ++i) {
    if (!m.V.row(i).allFinite()) {
      fail("vertex " + std::to_string(i) + " has a non-finite coordinate");
    }
  }
  auto check_indices = [&](const MatX3i& I, Eigen::Index n, const char* what) {
    for (Eigen::Index f = 0; f < I.rows(); ++f) {
      for (int k = 0; k < 3; ++k) {
        if (I(f, k) < 0 || I(f, k) >= n) {
          fail(std::string(what) + " index " + std::to_string(I(f, k)) + " of face " +
               std::to_string(f) + " out of range (0.." + std::to_string(n - 1) + ")");
        }
      }
    }
  };
  check_indices(m.F, nv, "vertex");
  auto check_corner_table = [&](const auto& T, const MatX3i& FT, const char* what) {
    if (T.rows() == 0 && FT.rows() == 0) return;
    if (FT.rows() != nf) {
      fail(std::string(what) + ": " + std::to_string(FT.rows()) + " index rows for " +
           std::to_string(nf) + " faces");
    }
    if (!T.allFinite()) fail(std::string("non-finite ") + what);
    check_indices(FT, T.rows(), what);
  };
  check_corner_table(m.UV, m.FUV, "texture coordinate");
  check_corner_table(m.N, m.FN, "normal");
  if (m.VC.rows() != 0) {
    if (m.VC.rows() != nv) {
      fail(std::to_string(m.VC.rows()) + " vertex colours for " + std::to_string(nv) + " vertices");
    }
    if (!m.VC.allFinite()) fail("non-finite vertex colour");
  }
  if (m.FC.rows() != 0) {
    if (m.FC.rows() != nf) {
      fail(std::to_string(m.FC.rows()) + " face colours for " + std::to_string(nf) + " faces");
    }
    if (!m.FC.allFinite()) fail("non-finite face colour");
  }
  if (!m.face_source.empty() && static_cast<Eigen::Index>(m.face_source.size()) != nf) {
    fail("face_source has " + std::to_string(m.face_source.size()) + " entries for " +
         std::to_string(nf) + " faces");
  }
  if (!m.face_material.empty()) {
    if (static_cast<Eigen::Index>(m.face_material.size()) != nf) {
      fail("face_material has " + std::to_string(m.face_material.size()) + " entries for " +
           std::to_string(nf) + " faces");
    }
    const int nm = static_cast<int>(m.materials.size());
    for (std::size_t f = 0; f < m.face_material.size(); ++f) {
      if (m.face_material[f] < -1 || m.face_material[f] >= nm) {
        fail("material index " + std::to_string(m.face_material[f]) + " of face " +
             std::to_string(f) + " out of range (-1.." + std::to_string(nm - 1) + ")");
      }
    }
  }
}

}  // namespace skelsym
