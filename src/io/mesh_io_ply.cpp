// Stanford PLY: ASCII and binary (both byte orders). Reads the `vertex` and `face` elements,
// skips every other element and property (lists included) by its declared type.

#include <cmath>
#include <cstring>

#include "mesh_io_detail.h"

namespace skelsym::io_detail {
namespace {

enum class PlyType { I8, U8, I16, U16, I32, U32, F32, F64 };
enum class PlyFormat { Ascii, BinaryLE, BinaryBE };

bool parse_type(std::string_view t, PlyType& out) {
  struct Entry { const char* name; PlyType type; };
  static const Entry kTypes[] = {
      {"char", PlyType::I8},    {"int8", PlyType::I8},     {"uchar", PlyType::U8},
      {"uint8", PlyType::U8},   {"short", PlyType::I16},   {"int16", PlyType::I16},
      {"ushort", PlyType::U16}, {"uint16", PlyType::U16},  {"int", PlyType::I32},
      {"int32", PlyType::I32},  {"uint", PlyType::U32},    {"uint32", PlyType::U32},
      {"float", PlyType::F32},  {"float32", PlyType::F32}, {"double", PlyType::F64},
      {"float64", PlyType::F64}};
  for (const Entry& e : kTypes) {
    if (t == e.name) {
      out = e.type;
      return true;
    }
  }
  return false;
}

std::size_t size_of(PlyType t) {
  switch (t) {
    case PlyType::I8: case PlyType::U8: return 1;
    case PlyType::I16: case PlyType::U16: return 2;
    case PlyType::I32: case PlyType::U32: case PlyType::F32: return 4;
    case PlyType::F64: return 8;
  }
  return 1;
}

bool is_integer_type(PlyType t) { return t != PlyType::F32 && t != PlyType::F64; }

// Integer colours are fractions of their type's range (8-bit is by far the most common).
double color_scale(PlyType t) {
  switch (t) {
    case PlyType::I8: case PlyType::U8: case PlyType::I32: case PlyType::U32: return 1.0 / 255.0;
    case PlyType::I16: case PlyType::U16: return 1.0 / 65535.0;
    default: return 1.0;
  }
}

struct PlyProperty {
  std::string name;
  bool list = false;
  PlyType count_type = PlyType::U8;
  PlyType type = PlyType::F32;
  int role = -1;  ///< slot in the record's value array, or -1 (skipped)
};

struct PlyElement {
  std::string name;
  std::int64_t count = 0;
  std::vector<PlyProperty> props;
};

bool host_is_little_endian() {
  const std::uint16_t one = 1;
  unsigned char b = 0;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

// Reads typed values from the data section, ASCII or binary.
class PlyReader {
 public:
  PlyReader(const std::string& path, const std::string& data, std::size_t body, PlyFormat fmt)
      : path_(path), data_(data), pos_(body), fmt_(fmt), sc_(path, data, false),
        swap_((fmt == PlyFormat::BinaryLE) != host_is_little_endian()) {
    sc_.seek(body);
  }

  void set_context(const std::string* element, std::int64_t record) {
    element_ = element;
    record_ = record;
  }

  double read(PlyType t) {
    if (fmt_ == PlyFormat::Ascii) return read_ascii(t);
    const std::size_t n = size_of(t);
    if (data_.size() - pos_ < n) premature_end();
    unsigned char b[8];
    std::memcpy(b, data_.data() + pos_, n);
    pos_ += n;
    if (swap_) std::reverse(b, b + n);
    switch (t) {
      case PlyType::I8: { std::int8_t v; std::memcpy(&v, b, 1); return v; }
      case PlyType::U8: return b[0];
      case PlyType::I16: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
      case PlyType::U16: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
      case PlyType::I32: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
      case PlyType::U32: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
      case PlyType::F32: { float v; std::memcpy(&v, b, 4); return static_cast<double>(v); }
      case PlyType::F64: { double v; std::memcpy(&v, b, 8); return v; }
    }
    return 0;
  }

  // A list length that cannot fit in the rest of the file is a corrupt or truncated file;
  // checking it first also keeps a lying length from allocating memory.
  std::int64_t read_list_count(PlyType count_type, PlyType item_type) {
    const double c = read(count_type);
    if (!(c >= 0) || c != std::floor(c)) fail("invalid list length " + std::to_string(c));
    const std::size_t min_item = fmt_ == PlyFormat::Ascii ? 2 : size_of(item_type);
    if (c > static_cast<double>(remaining() / min_item + 1)) premature_end();
    return static_cast<std::int64_t>(c);
  }

  // Binary elements without lists have a fixed record size: skip them in one step.
  bool skip_bytes(std::size_t n) {
    if (fmt_ == PlyFormat::Ascii) return false;
    if (data_.size() - pos_ < n) premature_end();
    pos_ += n;
    return true;
  }

  [[nodiscard]] std::size_t remaining() const {
    return fmt_ == PlyFormat::Ascii ? sc_.remaining() : data_.size() - pos_;
  }

  [[nodiscard]] bool at_end() {
    if (fmt_ == PlyFormat::Ascii) {
      sc_.skip_all();
      return sc_.eof();
    }
    return pos_ >= data_.size();
  }

  [[noreturn]] void fail(const std::string& reason) const {
    std::string where;
    if (element_ != nullptr) {
      where = "element '" + *element_ + "' record " + std::to_string(record_) + ": ";
    }
    if (fmt_ == PlyFormat::Ascii) sc_.fail(where + reason);
    throw_io(path_, where + reason);
  }

 private:
  [[noreturn]] void premature_end() const {
    fail("premature end of file (truncated, or counts in the header are wrong)");
  }

  double read_ascii(PlyType t) {
    const std::string_view tok = sc_.token();
    if (tok.empty()) premature_end();
    double v = 0;
    if (is_integer_type(t)) {
      std::int64_t i = 0;
      if (parse_int64(tok, i)) return static_cast<double>(i);
    }
    if (!parse_double(tok, v)) {
      fail("bad number '" + std::string(tok.substr(0, 40)) + "'");
    }
    return v;
  }

  const std::string& path_;
  const std::string& data_;
  std::size_t pos_;
  PlyFormat fmt_;
  Scanner sc_;
  bool swap_;
  const std::string* element_ = nullptr;
  std::int64_t record_ = 0;
};

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> w;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t s = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > s) w.push_back(line.substr(s, i - s));
  }
  return w;
}

// Vertex roles: 0-2 position, 3-5 normal, 6-9 colour, 10-11 texture coordinate.
int vertex_role(std::string_view n) {
  static const std::pair<const char*, int> kRoles[] = {
      {"x", 0}, {"y", 1}, {"z", 2}, {"nx", 3}, {"ny", 4}, {"nz", 5},
      {"normal_x", 3}, {"normal_y", 4}, {"normal_z", 5},
      {"red", 6}, {"green", 7}, {"blue", 8}, {"alpha", 9},
      {"r", 6}, {"g", 7}, {"b", 8}, {"a", 9},
      {"diffuse_red", 6}, {"diffuse_green", 7}, {"diffuse_blue", 8},
      {"s", 10}, {"t", 11}, {"u", 10}, {"v", 11},
      {"texture_u", 10}, {"texture_v", 11}, {"texture_s", 10}, {"texture_t", 11}};
  for (const auto& [name, role] : kRoles) {
    if (n == name) return role;
  }
  return -1;
}

// Face roles: 0-3 colour, 4 the index list.
int face_role(std::string_view n) {
  static const std::pair<const char*, int> kRoles[] = {
      {"red", 0}, {"green", 1}, {"blue", 2}, {"alpha", 3}, {"r", 0}, {"g", 1}, {"b", 2},
      {"a", 3}, {"diffuse_red", 0}, {"diffuse_green", 1}, {"diffuse_blue", 2},
      {"vertex_indices", 4}, {"vertex_index", 4}};
  for (const auto& [name, role] : kRoles) {
    if (n == name) return role;
  }
  return -1;
}

}  // namespace

SurfaceMesh read_ply(const std::string& path, const MeshReadOptions& options,
                     MeshReadReport& report) {
  const std::string data = read_file_bytes(path);
  if (data.compare(0, 4, "ply\n") != 0 && data.compare(0, 5, "ply\r\n") != 0) {
    throw_io(path, "not a PLY file (does not start with 'ply')");
  }

  // ---- header
  PlyFormat fmt = PlyFormat::Ascii;
  bool have_format = false;
  std::vector<PlyElement> elements;
  std::size_t pos = 0;
  std::size_t body = std::string::npos;
  int line_no = 0;
  auto header_fail = [&](const std::string& why) {
    throw_io(path, "line " + std::to_string(line_no) + ": " + why);
  };
  while (pos < data.size()) {
    const std::size_t nl = data.find('\n', pos);
    if (nl == std::string::npos) break;
    ++line_no;
    const std::string_view line(data.data() + pos, nl - pos);
    pos = nl + 1;
    const auto w = split_words(line);
    if (w.empty()) continue;
    if (w[0] == "ply" && line_no == 1) continue;
    if (w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") {
      body = pos;
      break;
    }
    if (w[0] == "format") {
      if (w.size() < 3 || w[2] != "1.0") header_fail("bad format line");
      if (w[1] == "ascii") fmt = PlyFormat::Ascii;
      else if (w[1] == "binary_little_endian") fmt = PlyFormat::BinaryLE;
      else if (w[1] == "binary_big_endian") fmt = PlyFormat::BinaryBE;
      else header_fail("unknown PLY format '" + std::string(w[1]) + "'");
      have_format = true;
    } else if (w[0] == "element") {
      std::int64_t count = 0;
      if (w.size() != 3 || !parse_int64(w[2], count) || count < 0) {
        header_fail("bad element line (expected 'element <name> <count>')");
      }
      elements.push_back({std::string(w[1]), count, {}});
    } else if (w[0] == "property") {
      if (elements.empty()) header_fail("property before any element");
      PlyProperty p;
      if (w.size() == 5 && w[1] == "list") {
        p.list = true;
        if (!parse_type(w[2], p.count_type) || !parse_type(w[3], p.type)) {
          header_fail("unknown property type in list property");
        }
        if (!is_integer_type(p.count_type)) header_fail("list length type must be an integer");
        p.name = std::string(w[4]);
      } else if (w.size() == 3) {
        if (!parse_type(w[1], p.type)) {
          header_fail("unknown property type '" + std::string(w[1]) + "'");
        }
        p.name = std::string(w[2]);
      } else {
        header_fail("bad property line");
      }
      elements.back().props.push_back(std::move(p));
    } else {
      header_fail("unknown header keyword '" + std::string(w[0].substr(0, 20)) + "'");
    }
  }
  if (body == std::string::npos) throw_io(path, "PLY header has no end_header (truncated?)");
  if (!have_format) throw_io(path, "PLY header has no format line");

  // ---- plan: roles, and a size check against the data actually present
  const std::size_t data_bytes = data.size() - body;
  double min_bytes = 0;
  PlyElement* vertex = nullptr;
  PlyElement* face = nullptr;
  for (PlyElement& e : elements) {
    double rec = 0;
    for (const PlyProperty& p : e.props) {
      rec += fmt == PlyFormat::Ascii ? 2.0
                                     : static_cast<double>(size_of(p.list ? p.count_type : p.type));
    }
    min_bytes += rec * static_cast<double>(e.count);
    if (e.name == "vertex" && vertex == nullptr) vertex = &e;
    if (e.name == "face" && face == nullptr) face = &e;
  }
  if (min_bytes > static_cast<double>(data_bytes) + 1.0) {
    throw_io(path, "header declares " + std::to_string(static_cast<std::int64_t>(min_bytes)) +
                       " bytes of data at least, but the file has " + std::to_string(data_bytes) +
                       " (truncated file or lying header)");
  }
  if (vertex == nullptr) throw_io(path, "PLY file has no 'vertex' element");
  if (vertex->count > (1 << 30) || (face != nullptr && face->count > (1 << 30))) {
    throw_io(path, "element count too large");
  }
  std::vector<std::string> ignored;
  bool has_xyz[3] = {false, false, false};
  bool has_role[12] = {};
  for (PlyProperty& p : vertex->props) {
    const int r = p.list ? -1 : vertex_role(p.name);
    if (r >= 0 && !has_role[r]) {
      p.role = r;
      has_role[r] = true;
      if (r < 3) has_xyz[r] = true;
    } else {
      ignored.push_back("vertex." + p.name);
    }
  }
  if (!has_xyz[0] || !has_xyz[1] || !has_xyz[2]) {
    throw_io(path, "the vertex element lacks x, y or z");
  }
  const bool v_normals = has_role[3] && has_role[4] && has_role[5];
  const bool v_colors = has_role[6] && has_role[7] && has_role[8];
  const bool v_uv = has_role[10] && has_role[11];
  bool f_has_role[5] = {};
  if (face != nullptr) {
    for (PlyProperty& p : face->props) {
      const int r = face_role(p.name);
      const bool ok = r >= 0 && !f_has_role[r] && (r == 4) == p.list;
      if (ok) {
        p.role = r;
        f_has_role[r] = true;
      } else {
        ignored.push_back("face." + p.name);
      }
    }
    if (!f_has_role[4]) throw_io(path, "the face element has no vertex_indices list");
  }
  const bool f_colors = f_has_role[0] && f_has_role[1] && f_has_role[2];

  // ---- data
  PolygonSoup s;
  const auto nv = static_cast<std::size_t>(vertex->count);
  s.V.reserve(nv * 3);
  if (v_normals) s.N.reserve(nv * 3);
  if (v_colors) s.VC.reserve(nv * 4);
  if (v_uv) s.UV.reserve(nv * 2);
  s.n_per_vertex = v_normals;
  s.uv_per_vertex = v_uv;
  if (face != nullptr) {
    s.corner_v.reserve(static_cast<std::size_t>(face->count) * 3);
    s.face_start.reserve(static_cast<std::size_t>(face->count) + 1);
  }
  PlyReader in(path, data, body, fmt);
  double val[12];
  for (PlyElement& e : elements) {
    const bool is_vertex = &e == vertex;
    const bool is_face = &e == face;
    if (!is_vertex && !is_face) {
      report.warnings.push_back("PLY element '" + e.name + "' (" + std::to_string(e.count) +
                                " records) ignored");
      if (e.props.empty()) continue;
      std::size_t record = 0;
      bool fixed = true;
      for (const PlyProperty& p : e.props) {
        fixed = fixed && !p.list;
        record += size_of(p.type);
      }
      in.set_context(&e.name, 0);
      if (fixed && in.skip_bytes(record * static_cast<std::size_t>(e.count))) continue;
    }
    for (std::int64_t r = 0; r < e.count; ++r) {
      in.set_context(&e.name, r);
      val[0] = val[1] = val[2] = 0.0;
      val[3] = val[4] = val[5] = 0.0;
      val[6] = val[7] = val[8] = val[9] = 1.0;
      val[10] = val[11] = 0.0;
      for (const PlyProperty& p : e.props) {
        if (p.list) {
          const std::int64_t n = in.read_list_count(p.count_type, p.type);
          if (is_face && p.role == 4) {
            for (std::int64_t k = 0; k < n; ++k) {
              const double idx = in.read(p.type);
              s.corner_v.push_back(idx >= -2147483648.0 && idx <= 2147483647.0
                                       ? static_cast<int>(idx)
                                       : -1);
            }
            s.face_start.push_back(static_cast<int>(s.corner_v.size()));
          } else {
            for (std::int64_t k = 0; k < n; ++k) in.read(p.type);
          }
        } else {
          const double x = in.read(p.type);
          if (p.role < 0) continue;
          if (is_vertex && p.role >= 6 && p.role <= 9) {
            val[p.role] = x * color_scale(p.type);
          } else if (is_face && p.role <= 3) {
            val[6 + p.role] = x * color_scale(p.type);
          } else {
            val[p.role] = x;
          }
        }
      }
      if (is_vertex) {
        s.V.insert(s.V.end(), {val[0], val[1], val[2]});
        if (v_normals) s.N.insert(s.N.end(), {val[3], val[4], val[5]});
        if (v_colors) s.VC.insert(s.VC.end(), {val[6], val[7], val[8], val[9]});
        if (v_uv) s.UV.insert(s.UV.end(), {val[10], val[11]});
      } else if (is_face && f_colors) {
        s.FC.insert(s.FC.end(), {val[6], val[7], val[8], val[9]});
      }
    }
  }
  in.set_context(nullptr, 0);
  if (!in.at_end()) report.warnings.push_back("data after the last PLY element ignored");
  if (!ignored.empty()) {
    std::string list;
    for (const std::string& n : ignored) list += (list.empty() ? "" : ", ") + n;
    report.warnings.push_back("PLY properties ignored: " + list);
  }
  if (v_colors) s.vc_count = static_cast<int>(nv);
  if (f_colors) s.fc_count = s.num_faces();
  return finish_mesh(std::move(s), path, options, report);
}

namespace {

class PlyWriter {
 public:
  PlyWriter(std::string& out, bool binary, int precision)
      : out_(out), binary_(binary), precision_(precision), swap_(!host_is_little_endian()) {}

  void f64(double v) { put(v); }
  void u8(unsigned v) { put(static_cast<std::uint8_t>(v)); }
  void i32(int v) { put(static_cast<std::int32_t>(v)); }
  void end_record() {
    if (!binary_) out_.back() = '\n';  // replaces the separator after the last value
  }

 private:
  template <typename T>
  void put(T v) {
    if (binary_) {
      unsigned char b[sizeof(T)];
      std::memcpy(b, &v, sizeof(T));
      if (swap_) std::reverse(b, b + sizeof(T));
      out_.append(reinterpret_cast<const char*>(b), sizeof(T));
      return;
    }
    if constexpr (std::is_floating_point_v<T>) {
      append_double(out_, static_cast<double>(v), precision_);
    } else {
      append_int(out_, static_cast<std::int64_t>(v));
    }
    out_ += ' ';
  }

  std::string& out_;
  bool binary_;
  int precision_;
  bool swap_;
};

}  // namespace

std::string format_ply(const SurfaceMesh& m, const MeshWriteOptions& o,
                       std::vector<std::string>& warnings) {
  const PerVertexAttributes a = per_vertex_attributes(m, "PLY", warnings);
  const std::vector<double>& N = a.N;
  const std::vector<double>& UV = a.UV;
  const bool vc = a.vc, fc = a.fc, vc8 = a.vc8, fc8 = a.fc8;

  std::string out;
  out += "ply\nformat ";
  out += o.binary ? "binary_little_endian" : "ascii";
  out += " 1.0\ncomment skelsym\nelement vertex ";
  append_int(out, m.num_vertices());
  out += "\nproperty double x\nproperty double y\nproperty double z\n";
  if (!N.empty()) out += "property double nx\nproperty double ny\nproperty double nz\n";
  const char* vct = vc8 ? "uchar" : "double";
  if (vc) {
    for (const char* c : {"red", "green", "blue", "alpha"}) {
      out += std::string("property ") + vct + " " + c + "\n";
    }
  }
  if (!UV.empty()) out += "property double s\nproperty double t\n";
  out += "element face ";
  append_int(out, m.num_faces());
  out += "\nproperty list uchar int vertex_indices\n";
  const char* fct = fc8 ? "uchar" : "double";
  if (fc) {
    for (const char* c : {"red", "green", "blue", "alpha"}) {
      out += std::string("property ") + fct + " " + c + "\n";
    }
  }
  out += "end_header\n";

  PlyWriter w(out, o.binary, o.precision);
  for (int i = 0; i < m.num_vertices(); ++i) {
    const auto ui = static_cast<std::size_t>(i);
    for (int k = 0; k < 3; ++k) w.f64(m.V(i, k));
    if (!N.empty()) {
      for (std::size_t k = 0; k < 3; ++k) w.f64(N[3 * ui + k]);
    }
    if (vc) {
      for (int k = 0; k < 4; ++k) {
        if (vc8) w.u8(static_cast<unsigned>(std::lround(m.VC(i, k) * 255.0)));
        else w.f64(m.VC(i, k));
      }
    }
    if (!UV.empty()) {
      for (std::size_t k = 0; k < 2; ++k) w.f64(UV[2 * ui + k]);
    }
    w.end_record();
  }
  for (int f = 0; f < m.num_faces(); ++f) {
    w.u8(3);
    for (int k = 0; k < 3; ++k) w.i32(m.F(f, k));
    if (fc) {
      for (int k = 0; k < 4; ++k) {
        if (fc8) w.u8(static_cast<unsigned>(std::lround(m.FC(f, k) * 255.0)));
        else w.f64(m.FC(f, k));
      }
    }
    w.end_record();
  }
  return out;
}

}  // namespace skelsym::io_detail
