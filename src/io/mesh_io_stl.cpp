// STL, ASCII and binary. STL stores unconnected triangles: identical positions are merged into
// shared vertices (numbered by first occurrence, so the result is deterministic). Facet normals
// are not kept; the writer recomputes them from the geometry.

#include <cmath>
#include <cstring>
#include <unordered_map>

#include <Eigen/Geometry>

#include "mesh_io_detail.h"

namespace skelsym::io_detail {
namespace {

struct PositionKey {
  std::uint64_t bits[3];
  bool operator==(const PositionKey& o) const {
    return bits[0] == o.bits[0] && bits[1] == o.bits[1] && bits[2] == o.bits[2];
  }
};

struct PositionHash {
  std::size_t operator()(const PositionKey& k) const {
    std::uint64_t h = 1469598103934665603ull;
    for (std::uint64_t b : k.bits) {
      h ^= b + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    }
    return static_cast<std::size_t>(h);
  }
};

// Merges exactly equal positions; -0.0 and +0.0 are the same point.
class VertexMerger {
 public:
  explicit VertexMerger(std::size_t expected_corners) { map_.reserve(expected_corners / 4 + 16); }

  int add(double x, double y, double z, PolygonSoup& s) {
    PositionKey key{};
    const double c[3] = {x + 0.0, y + 0.0, z + 0.0};  // + 0.0 turns -0.0 into +0.0
    for (int k = 0; k < 3; ++k) std::memcpy(&key.bits[k], &c[k], 8);
    const auto [it, inserted] = map_.emplace(key, s.num_vertices());
    if (inserted) s.V.insert(s.V.end(), {x, y, z});  // the first occurrence's exact values
    return it->second;
  }

 private:
  std::unordered_map<PositionKey, int, PositionHash> map_;
};

std::uint32_t read_u32_le(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

float read_f32_le(const unsigned char* p) {
  const std::uint32_t u = read_u32_le(p);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

bool starts_with_solid(const std::string& data) {
  std::size_t i = 0;
  while (i < data.size() && (data[i] == ' ' || data[i] == '\t' || data[i] == '\r' ||
                             data[i] == '\n')) {
    ++i;
  }
  return data.compare(i, 5, "solid") == 0;
}

// Some binary writers put "solid" in the 80-byte header, so the size test decides; an ASCII
// file whose length happens to fit is recognised by being text with facets.
bool looks_ascii(const std::string& data) {
  if (!starts_with_solid(data)) return false;
  const std::size_t n = std::min<std::size_t>(data.size(), 4096);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(data[i]);
    if (c < 9 || (c > 13 && c < 32) || c > 126) return false;
  }
  return data.find("facet", 0) != std::string::npos;
}

SurfaceMesh read_binary_stl(const std::string& path, const std::string& data,
                            const MeshReadOptions& options, MeshReadReport& report) {
  const auto* b = reinterpret_cast<const unsigned char*>(data.data());
  const std::uint32_t n = read_u32_le(b + 80);
  PolygonSoup s;
  VertexMerger merge(static_cast<std::size_t>(n) * 3);
  s.corner_v.reserve(static_cast<std::size_t>(n) * 3);
  s.face_start.reserve(static_cast<std::size_t>(n) + 1);
  for (std::uint32_t f = 0; f < n; ++f) {
    const unsigned char* r = b + 84 + 50 * static_cast<std::size_t>(f);
    for (int k = 0; k < 3; ++k) {
      const unsigned char* p = r + 12 + 12 * k;  // skip the facet normal
      const double x = read_f32_le(p), y = read_f32_le(p + 4), z = read_f32_le(p + 8);
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
        throw_invalid(path, "facet " + std::to_string(f) + " has a non-finite coordinate");
      }
      s.corner_v.push_back(merge.add(x, y, z, s));
    }
    s.face_start.push_back(static_cast<int>(s.corner_v.size()));
  }
  return finish_mesh(std::move(s), path, options, report);
}

SurfaceMesh read_ascii_stl(const std::string& path, const std::string& data,
                           const MeshReadOptions& options, MeshReadReport& report) {
  reject_binary_text(path, data);
  Scanner sc(path, data, false);
  PolygonSoup s;
  s.text_positions = true;
  s.text = data;
  VertexMerger merge(data.size() / 40);
  auto expect = [&](std::string_view word) {
    const std::size_t at = (sc.skip_all(), sc.offset());
    const std::string_view t = sc.token();
    if (t != word) {
      sc.fail_at(at, t.empty() ? "unexpected end of file, expected '" + std::string(word) + "'"
                               : "expected '" + std::string(word) + "', got '" +
                                     std::string(t.substr(0, 40)) + "'");
    }
  };
  int solids = 0;
  bool in_solid = false;
  while (true) {
    const std::size_t at = (sc.skip_all(), sc.offset());
    const std::string_view t = sc.token();
    if (t.empty()) break;
    if (t == "solid") {
      if (in_solid) sc.fail_at(at, "'solid' inside a solid (missing endsolid)");
      sc.rest_of_line();  // the solid's name
      in_solid = true;
      ++solids;
    } else if (t == "endsolid") {
      if (!in_solid) sc.fail_at(at, "'endsolid' without 'solid'");
      sc.rest_of_line();
      in_solid = false;
    } else if (t == "facet") {
      if (!in_solid) sc.fail_at(at, "'facet' outside a solid");
      expect("normal");
      for (int k = 0; k < 3; ++k) sc.number("facet normal component");
      expect("outer");
      expect("loop");
      for (int k = 0; k < 3; ++k) {
        const std::size_t vat = (sc.skip_all(), sc.offset());
        expect("vertex");
        const double x = sc.number("vertex coordinate");
        const double y = sc.number("vertex coordinate");
        const double z = sc.number("vertex coordinate");
        if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
          sc.fail_invalid_at(vat, "non-finite vertex coordinate");
        }
        s.corner_v.push_back(merge.add(x, y, z, s));
      }
      expect("endloop");
      expect("endfacet");
      s.face_start.push_back(static_cast<int>(s.corner_v.size()));
      s.face_pos.push_back(at);
    } else {
      sc.fail_at(at, "unexpected '" + std::string(t.substr(0, 40)) + "' in ASCII STL");
    }
  }
  if (solids == 0) throw_io(path, "not an STL file (no 'solid')");
  if (in_solid) report.warnings.push_back("ASCII STL ends without 'endsolid'");
  return finish_mesh(std::move(s), path, options, report);
}

// With `as_float`, from the float-rounded corners binary STL stores, so that writing a mesh
// read from binary STL reproduces the file.
Vec3 face_normal(const SurfaceMesh& m, int f, bool as_float) {
  auto corner = [&](int k) {
    // Through a volatile float: GCC 12 at -O3 dropped the rounding of
    // `static_cast<double>(static_cast<float>(x))` here (measured: 9797 of homer's 9856
    // normals differed between a mesh and its own binary-STL read-back; -O2 was right), and
    // earlier `p.cast<float>().cast<double>()` left two of three components unrounded.
    Vec3 p;
    for (int d = 0; d < 3; ++d) {
      const double x = m.V(m.F(f, k), d);
      if (as_float) {
        const volatile float rounded = static_cast<float>(x);
        p[d] = rounded;
      } else {
        p[d] = x;
      }
    }
    return p;
  };
  const Vec3 a = corner(0), b = corner(1), c = corner(2);
  const Vec3 n = (b - a).cross(c - a);
  const double len = n.norm();
  return len > 0 ? Vec3(n / len) : Vec3::Zero();
}

void put_u32_le(std::string& out, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) out += static_cast<char>((v >> (8 * k)) & 0xffu);
}

void put_f32_le(std::string& out, double v) {
  const auto f = static_cast<float>(v);
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  put_u32_le(out, u);
}

}  // namespace

SurfaceMesh read_stl(const std::string& path, const MeshReadOptions& options,
                     MeshReadReport& report) {
  const std::string data = read_file_bytes(path);
  if (data.size() >= 84) {
    const std::uint32_t n = read_u32_le(reinterpret_cast<const unsigned char*>(data.data()) + 80);
    const std::uint64_t expected = 84 + 50 * static_cast<std::uint64_t>(n);
    if (expected == data.size() && !looks_ascii(data)) {
      return read_binary_stl(path, data, options, report);
    }
    if (!starts_with_solid(data)) {
      throw_io(path, "not an STL file: no 'solid' header (so not ASCII) and " +
                         std::to_string(data.size()) + " bytes, but a binary STL with " +
                         std::to_string(n) + " triangles has " + std::to_string(expected) +
                         " (truncated or garbage)");
    }
  } else if (!starts_with_solid(data)) {
    throw_io(path, "not an STL file (" + std::to_string(data.size()) +
                       " bytes: too short for binary STL, and no 'solid' header)");
  }
  return read_ascii_stl(path, data, options, report);
}

std::string format_stl(const SurfaceMesh& m, const MeshWriteOptions& o,
                       std::vector<std::string>& warnings) {
  if (m.has_vertex_colors() || m.has_face_colors() || m.has_uv() || m.has_normals() ||
      !m.materials.empty()) {
    warnings.push_back("STL stores positions only; colours, UVs, normals and materials not "
                       "written");
  }
  std::string out;
  const int nf = m.num_faces();
  if (o.binary) {
    warnings.push_back("binary STL stores 32-bit floats; coordinates rounded to float");
    out.reserve(84 + 50 * static_cast<std::size_t>(nf));
    // The header must not start with "solid", or readers that trust the prefix take it for
    // ASCII.
    std::string header = "skelsym binary STL";
    header.resize(80, ' ');
    out += header;
    put_u32_le(out, static_cast<std::uint32_t>(nf));
    for (int f = 0; f < nf; ++f) {
      const Vec3 n = face_normal(m, f, true);
      for (int k = 0; k < 3; ++k) put_f32_le(out, n[k]);
      for (int c = 0; c < 3; ++c) {
        for (int k = 0; k < 3; ++k) put_f32_le(out, m.V(m.F(f, c), k));
      }
      out += '\0';
      out += '\0';
    }
    return out;
  }
  out.reserve(static_cast<std::size_t>(nf) * 250);
  out += "solid skelsym\n";
  for (int f = 0; f < nf; ++f) {
    const Vec3 n = face_normal(m, f, false);
    out += "  facet normal ";
    for (int k = 0; k < 3; ++k) {
      if (k) out += ' ';
      append_double(out, n[k], o.precision);
    }
    out += "\n    outer loop\n";
    for (int c = 0; c < 3; ++c) {
      out += "      vertex ";
      for (int k = 0; k < 3; ++k) {
        if (k) out += ' ';
        append_double(out, m.V(m.F(f, c), k), o.precision);
      }
      out += '\n';
    }
    out += "    endloop\n  endfacet\n";
  }
  out += "endsolid skelsym\n";
  return out;
}

}  // namespace skelsym::io_detail
