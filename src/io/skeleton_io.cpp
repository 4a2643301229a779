#include "skelsym/io/skeleton_io.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <ostream>
#include <set>
#include <sstream>
#include <string_view>

#include <nlohmann/json.hpp>

#include "skelsym/core/exceptions.h"
#include "skelsym/core/normalization.h"
#include "skelsym/io/atomic_file.h"
#include "skelsym/skeleton/key_graph.h"
#include "skelsym/skeleton/skeleton_paths.h"

namespace skelsym {

namespace {

using nlohmann::json;

constexpr const char* kFormat = "skelsym-skeleton";
constexpr int kVersion = 1;

// Shortest decimal text that reads back to the same double (locale-independent).
std::string exact(double x) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw IoError(path + ": read error");
  return ss.str();
}

void check_info(const SkeletonGraph& g, const SkeletonFileInfo& info, const std::string& what) {
  std::set<std::string> keys{"path", "vertices", "generator"};
  auto add_key = [&](const std::string& k) {
    if (!keys.insert(k).second)
      throw InvalidInput(what + ": source metadata key \"" + k + "\" is reserved or repeated");
  };
  for (const auto& [k, v] : info.strings) add_key(k);
  for (const auto& [k, v] : info.numbers) {
    add_key(k);
    if (!std::isfinite(v))
      throw InvalidInput(what + ": source metadata \"" + k + "\" is not a finite number");
  }
  if (info.source_vertices >= 0 && g.has_samples())
    for (int i = 0; i < g.num_nodes(); ++i)
      if (!g.samples[i].empty() && g.samples[i].back() >= info.source_vertices)
        throw InvalidInput(what + ": node " + std::to_string(i) + " holds sample " +
                           std::to_string(g.samples[i].back()) + " but the source has only " +
                           std::to_string(info.source_vertices));
}

json to_json(const SkeletonGraph& g, const SkeletonFileInfo& info) {
  const KeyGraph k = key_graph(g);
  json doc;
  doc["format"] = kFormat;
  doc["version"] = kVersion;
  doc["dimension"] = g.dimension;
  doc["units"] = "input";
  doc["normalization"] = {{"offset", {g.normalization.offset.x(), g.normalization.offset.y(),
                                      g.normalization.offset.z()}},
                          {"scale", g.normalization.scale}};
  const bool has_radius = g.radius.size() != 0, has_sdf = g.sdf.size() != 0;
  const bool has_samples = g.has_samples();
  doc["has_radius"] = has_radius;
  doc["has_sdf"] = has_sdf;
  doc["has_samples"] = has_samples;

  json nodes = json::array();
  for (int i = 0; i < g.num_nodes(); ++i) {
    json n;
    n["id"] = i;
    n["position"] = {g.positions(i, 0), g.positions(i, 1), g.positions(i, 2)};
    // NaN has no JSON spelling; null stands for "not computed".
    auto value = [](double x) { return std::isnan(x) ? json(nullptr) : json(x); };
    if (has_radius) n["radius"] = value(g.radius[i]);
    if (has_sdf) n["sdf"] = value(g.sdf[i]);
    if (has_samples) n["samples"] = g.samples[i];
    nodes.push_back(std::move(n));
  }
  doc["nodes"] = std::move(nodes);
  json edges = json::array();
  for (const auto& e : g.edges) edges.push_back({e[0], e[1]});
  doc["edges"] = std::move(edges);
  doc["end_nodes"] = k.end_nodes;
  doc["junctions"] = k.junctions;
  json branches = json::array();
  for (const Branch& b : k.branches)
    branches.push_back({{"from", b.from}, {"to", b.to}, {"nodes", b.nodes}, {"length", b.length}});
  doc["branches"] = std::move(branches);
  doc["loops"] = k.num_loops;

  json source = json::object();
  source["path"] = info.source_path.empty() ? json(nullptr) : json(info.source_path);
  source["vertices"] = info.source_vertices >= 0 ? json(info.source_vertices) : json(nullptr);
  source["generator"] = info.generator.empty() ? json(nullptr) : json(info.generator);
  for (const auto& [key, v] : info.strings) source[key] = v;
  for (const auto& [key, v] : info.numbers) source[key] = v;
  doc["source"] = std::move(source);
  return doc;
}

// One top-level key per line, and one element per line for the long lists (nodes, edges,
// branches): readable and diff-friendly without putting every sample id on its own line, as
// dump(2) would. Keys come out sorted (nlohmann's object is a std::map), so the text is
// deterministic; numbers use nlohmann's shortest round-trip formatting.
std::string layout(const json& doc) {
  std::string out = "{\n";
  std::size_t k = 0;
  for (const auto& [key, value] : doc.items()) {
    out += "  " + json(key).dump() + ": ";
    if (value.is_array() && !value.empty() && (value[0].is_object() || value[0].is_array())) {
      out += "[\n";
      for (std::size_t i = 0; i < value.size(); ++i)
        out += "    " + value[i].dump() + (i + 1 < value.size() ? ",\n" : "\n");
      out += "  ]";
    } else {
      out += value.dump();
    }
    out += ++k < doc.size() ? ",\n" : "\n";
  }
  return out + "}\n";
}

// ---- reading helpers: every type mismatch becomes an IoError naming the path and field ----

struct Reader {
  const std::string& path;

  [[noreturn]] void fail(const std::string& msg) const { throw IoError(path + ": " + msg); }
  [[noreturn]] void invalid(const std::string& msg) const { throw InvalidInput(path + ": " + msg); }

  const json& field(const json& obj, const char* key, const std::string& where) const {
    const auto it = obj.find(key);
    if (it == obj.end()) fail(where + " has no \"" + key + "\"");
    return *it;
  }
  double number(const json& v, const std::string& where) const {
    if (!v.is_number()) fail(where + " must be a number");
    return v.get<double>();
  }
  // null → NaN (how NaN is written)
  double number_or_nan(const json& v, const std::string& where) const {
    if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
    return number(v, where);
  }
  int integer(const json& v, const std::string& where) const {
    if (!v.is_number_integer()) fail(where + " must be an integer");
    const auto x = v.get<long long>();
    if (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max())
      invalid(where + " is out of range");
    return static_cast<int>(x);
  }
  bool boolean(const json& v, const std::string& where) const {
    if (!v.is_boolean()) fail(where + " must be true or false");
    return v.get<bool>();
  }
  const json& array(const json& v, const std::string& where) const {
    if (!v.is_array()) fail(where + " must be an array");
    return v;
  }
  std::vector<int> int_list(const json& v, const std::string& where) const {
    std::vector<int> out;
    for (const json& x : array(v, where)) out.push_back(integer(x, where + " entry"));
    return out;
  }
  Vec3 vec3(const json& v, const std::string& where) const {
    if (!v.is_array() || v.size() != 3) fail(where + " must be an array of 3 numbers");
    Vec3 p;
    for (int c = 0; c < 3; ++c) {
      if (v[c].is_null()) invalid(where + " has a NaN coordinate");
      p[c] = number(v[c], where);
    }
    return p;
  }
};

SkeletonFile from_json(const json& doc, const std::string& path) {
  const Reader r{path};
  if (!doc.is_object()) r.fail("not a skelsym skeleton document (top level is not an object)");
  const auto fmt = doc.find("format");
  if (fmt == doc.end() || !fmt->is_string() || fmt->get<std::string>() != kFormat)
    r.fail(std::string("not a skelsym skeleton document (\"format\" must be \"") + kFormat + "\")");
  const int version = r.integer(r.field(doc, "version", "the document"), "\"version\"");
  if (version != kVersion)
    r.fail("skeleton format version " + std::to_string(version) + " is not supported (this " +
           "library reads version " + std::to_string(kVersion) + ")");
  if (const auto u = doc.find("units"); u != doc.end() && (!u->is_string() || *u != "input"))
    r.fail("\"units\" must be \"input\"");

  SkeletonFile out;
  SkeletonGraph& g = out.skeleton;
  g.dimension = r.integer(r.field(doc, "dimension", "the document"), "\"dimension\"");
  const json& norm = r.field(doc, "normalization", "the document");
  if (!norm.is_object()) r.fail("\"normalization\" must be an object");
  g.normalization.offset = r.vec3(r.field(norm, "offset", "\"normalization\""), "normalization offset");
  g.normalization.scale = r.number(r.field(norm, "scale", "\"normalization\""), "normalization scale");

  auto flag = [&](const char* key) {
    const auto it = doc.find(key);
    return it != doc.end() && r.boolean(*it, std::string("\"") + key + "\"");
  };
  const bool has_radius = flag("has_radius"), has_sdf = flag("has_sdf"),
             has_samples = flag("has_samples");

  const json& nodes = r.array(r.field(doc, "nodes", "the document"), "\"nodes\"");
  const int n = static_cast<int>(nodes.size());
  g.positions.resize(n, 3);
  if (has_radius) g.radius.resize(n);
  if (has_sdf) g.sdf.resize(n);
  if (has_samples) g.samples.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const json& node = nodes[i];
    const std::string where = "node " + std::to_string(i);
    if (!node.is_object()) r.fail(where + " must be an object");
    const int id = r.integer(r.field(node, "id", where), where + " id");
    if (id != i)
      r.invalid(where + " has id " + std::to_string(id) + "; ids must be 0.." +
                std::to_string(n - 1) + " in order");
    g.positions.row(i) = r.vec3(r.field(node, "position", where), where + " position").transpose();
    if (has_radius) g.radius[i] = r.number_or_nan(r.field(node, "radius", where), where + " radius");
    if (has_sdf) g.sdf[i] = r.number_or_nan(r.field(node, "sdf", where), where + " sdf");
    if (has_samples) g.samples[i] = r.int_list(r.field(node, "samples", where), where + " samples");
  }

  std::set<std::pair<int, int>> seen;
  for (const json& e : r.array(r.field(doc, "edges", "the document"), "\"edges\"")) {
    if (!e.is_array() || e.size() != 2) r.fail("each edge must be an array [a, b]");
    int a = r.integer(e[0], "edge end"), b = r.integer(e[1], "edge end");
    const std::string name = "edge [" + std::to_string(a) + ", " + std::to_string(b) + "]";
    if (a < 0 || a >= n || b < 0 || b >= n)
      r.invalid(name + " refers to a node that does not exist (" + std::to_string(n) + " nodes)");
    if (a == b) r.invalid(name + " is a self-loop");
    if (a > b) std::swap(a, b);
    if (!seen.emplace(a, b).second) r.invalid(name + " is a duplicate");
    g.edges.push_back({a, b});
  }

  const json& src = doc.contains("source") ? doc["source"] : json::object();
  if (!src.is_object()) r.fail("\"source\" must be an object");
  for (const auto& [key, v] : src.items()) {
    if (key == "path") {
      if (!v.is_null() && !v.is_string()) r.fail("source path must be a string or null");
      if (v.is_string()) out.info.source_path = v.get<std::string>();
    } else if (key == "vertices") {
      if (!v.is_null()) out.info.source_vertices = r.integer(v, "source vertices");
    } else if (key == "generator") {
      if (!v.is_null() && !v.is_string()) r.fail("source generator must be a string or null");
      if (v.is_string()) out.info.generator = v.get<std::string>();
    } else if (v.is_string()) {
      out.info.strings.emplace_back(key, v.get<std::string>());
    } else if (v.is_number()) {
      out.info.numbers.emplace_back(key, v.get<double>());
    } else {
      out.info.strings.emplace_back(key, v.dump());  // keep other JSON values as their text
    }
  }

  check_skeleton_graph(g, path);
  check_info(g, out.info, path);

  // Derived fields are optional (a hand-written file may leave them out) but, when present,
  // must agree with the edges: a file edited in one place only would otherwise lie.
  const KeyGraph k = key_graph(g);
  if (doc.contains("end_nodes") && r.int_list(doc["end_nodes"], "\"end_nodes\"") != k.end_nodes)
    r.invalid("\"end_nodes\" disagrees with the edges (remove it or recompute it)");
  if (doc.contains("junctions") && r.int_list(doc["junctions"], "\"junctions\"") != k.junctions)
    r.invalid("\"junctions\" disagrees with the edges (remove it or recompute it)");
  if (doc.contains("loops") && r.integer(doc["loops"], "\"loops\"") != k.num_loops)
    r.invalid("\"loops\" disagrees with the edges (remove it or recompute it)");
  if (doc.contains("branches")) {
    const json& bs = r.array(doc["branches"], "\"branches\"");
    if (bs.size() != k.branches.size())
      r.invalid("\"branches\" lists " + std::to_string(bs.size()) + " branches, the edges give " +
                std::to_string(k.branches.size()));
    for (std::size_t i = 0; i < bs.size(); ++i) {
      const std::string where = "branch " + std::to_string(i);
      if (!bs[i].is_object()) r.fail(where + " must be an object");
      const Branch& b = k.branches[i];
      const double len = r.number(r.field(bs[i], "length", where), where + " length");
      if (r.integer(r.field(bs[i], "from", where), where + " from") != b.from ||
          r.integer(r.field(bs[i], "to", where), where + " to") != b.to ||
          r.int_list(r.field(bs[i], "nodes", where), where + " nodes") != b.nodes ||
          !(std::abs(len - b.length) <= 1e-9 * (1.0 + b.length)))
        r.invalid(where + " disagrees with the edges (remove \"branches\" or recompute it)");
    }
  }
  return out;
}

struct ObjPolyline {
  MatX3d V;
  std::vector<std::array<int, 2>> edges;
};

ObjPolyline parse_obj(const std::string& path) {
  std::istringstream in(read_text(path));
  std::vector<Vec3> verts;
  std::vector<std::array<int, 2>> edges;
  std::string line;
  int line_no = 0;
  auto fail = [&](const std::string& msg) {
    throw IoError(path + ":" + std::to_string(line_no) + ": " + msg);
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string tag;
    if (!(ls >> tag) || tag[0] == '#') continue;
    if (tag == "v") {
      Vec3 p;
      std::string tok;
      for (int c = 0; c < 3; ++c) {
        if (!(ls >> tok)) fail("a vertex needs 3 coordinates");
        const auto res = std::from_chars(tok.data(), tok.data() + tok.size(), p[c]);
        if (res.ec != std::errc() || res.ptr != tok.data() + tok.size())
          fail("cannot read coordinate \"" + tok + "\"");
      }
      verts.push_back(p);
    } else if (tag == "l") {
      std::vector<int> ids;
      std::string tok;
      while (ls >> tok) {
        tok = tok.substr(0, tok.find('/'));
        int idx = 0;
        const auto res = std::from_chars(tok.data(), tok.data() + tok.size(), idx);
        if (res.ec != std::errc() || res.ptr != tok.data() + tok.size() || idx == 0)
          fail("cannot read line index \"" + tok + "\"");
        const int nv = static_cast<int>(verts.size());
        const int id = idx > 0 ? idx - 1 : nv + idx;  // negative: relative to the last vertex
        if (id < 0 || id >= nv) fail("line index " + tok + " refers to no vertex");
        ids.push_back(id);
      }
      if (ids.size() < 2) fail("a line element needs at least 2 vertices");
      for (std::size_t i = 1; i < ids.size(); ++i) edges.push_back({ids[i - 1], ids[i]});
    } else if (tag == "f") {
      fail("has faces: this is a mesh, not a skeleton polyline");
    }
  }
  ObjPolyline o;
  o.V.resize(static_cast<Eigen::Index>(verts.size()), 3);
  for (std::size_t i = 0; i < verts.size(); ++i) o.V.row(static_cast<Eigen::Index>(i)) = verts[i].transpose();
  o.edges = std::move(edges);
  return o;
}

}  // namespace

void write_skeleton_json(const std::string& json_path, const SkeletonGraph& g,
                         const SkeletonFileInfo& info) {
  check_skeleton_graph(g, json_path);
  check_info(g, info, json_path);
  std::string text;
  try {
    text = layout(to_json(g, info));
  } catch (const json::exception& e) {  // e.g. a metadata string that is not UTF-8
    throw InvalidInput(json_path + ": cannot encode the skeleton metadata (" + e.what() + ")");
  }
  write_file_atomically(json_path, [&](std::ostream& os) { os << text; }, true);
}

void write_skeleton_obj(const std::string& obj_path, const SkeletonGraph& g) {
  check_skeleton_graph(g, obj_path);
  std::string text;
  text += "# skelsym skeleton polyline (format skelsym-skeleton, version 1)\n";
  text += "# " + std::to_string(g.num_nodes()) + " nodes, " + std::to_string(g.num_edges()) +
          " edges; vertex k is node k-1; the JSON file beside it holds the rest\n";
  for (int i = 0; i < g.num_nodes(); ++i)
    text += "v " + exact(g.positions(i, 0)) + " " + exact(g.positions(i, 1)) + " " +
            exact(g.positions(i, 2)) + "\n";
  for (const auto& e : g.edges)
    text += "l " + std::to_string(e[0] + 1) + " " + std::to_string(e[1] + 1) + "\n";
  write_file_atomically(obj_path, [&](std::ostream& os) { os << text; }, true);
}

void write_skeleton(const std::string& obj_path, const std::string& json_path,
                    const SkeletonGraph& g, const SkeletonFileInfo& info) {
  check_skeleton_graph(g, json_path);
  check_info(g, info, json_path);
  write_skeleton_json(json_path, g, info);
  write_skeleton_obj(obj_path, g);
}

SkeletonFile read_skeleton_file(const std::string& json_path) {
  const std::string text = read_text(json_path);
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    throw IoError(json_path + ": malformed JSON (" + e.what() + ")");
  }
  try {
    return from_json(doc, json_path);
  } catch (const Error&) {
    throw;
  } catch (const json::exception& e) {  // a type mismatch our checks did not anticipate
    throw IoError(json_path + ": " + e.what());
  }
}

SkeletonGraph read_skeleton(const std::string& json_path) {
  return read_skeleton_file(json_path).skeleton;
}

SkeletonGraph read_skeleton_pair(const std::string& obj_path, const std::string& json_path) {
  SkeletonGraph g = read_skeleton(json_path);
  const ObjPolyline o = parse_obj(obj_path);
  const std::string both = obj_path + " and " + json_path;
  if (o.V.rows() != g.num_nodes())
    throw InvalidInput(both + " disagree: " + std::to_string(o.V.rows()) + " OBJ vertices, " +
                       std::to_string(g.num_nodes()) + " JSON nodes");
  const double tol = 1e-9 * std::max(1.0, bounding_box_diagonal(g.positions));
  for (int i = 0; i < g.num_nodes(); ++i)
    if (!((o.V.row(i) - g.positions.row(i)).norm() <= tol))
      throw InvalidInput(both + " disagree on the position of node " + std::to_string(i));
  std::set<std::pair<int, int>> a, b;
  for (const auto& e : o.edges)
    if (!a.emplace(std::min(e[0], e[1]), std::max(e[0], e[1])).second || e[0] == e[1])
      throw InvalidInput(obj_path + ": duplicate edge or self-loop at vertex " +
                         std::to_string(e[0] + 1));
  for (const auto& e : g.edges) b.emplace(e[0], e[1]);
  if (a != b) throw InvalidInput(both + " disagree on the edges");
  return g;
}

SkeletonGraph read_tgf(const std::string& path) {
  std::istringstream in(read_text(path));
  std::string line;
  int line_no = 0, section = 0;  // 0 joints, 1 bones, 2 done
  std::map<long long, int> index_of;
  std::vector<Vec3> joints;
  std::vector<std::array<int, 2>> edges;
  std::set<std::pair<int, int>> seen;
  auto where = [&] { return path + ":" + std::to_string(line_no); };
  while (section < 2 && std::getline(in, line)) {
    ++line_no;
    std::istringstream ls(line);
    std::string first;
    if (!(ls >> first)) continue;
    if (first[0] == '#') {
      ++section;
      continue;
    }
    ls.clear();
    ls.str(line);
    if (section == 0) {
      long long id = 0;
      Vec3 p;
      if (!(ls >> id >> p[0] >> p[1] >> p[2])) throw IoError(where() + ": expected `id x y z`");
      if (!p.allFinite()) throw InvalidInput(where() + ": joint has a non-finite coordinate");
      if (!index_of.emplace(id, static_cast<int>(joints.size())).second)
        throw InvalidInput(where() + ": joint id " + std::to_string(id) + " repeated");
      joints.push_back(p);
    } else {
      long long a = 0, b = 0;
      if (!(ls >> a >> b)) throw IoError(where() + ": expected `a b` (a bone)");
      const auto ia = index_of.find(a), ib = index_of.find(b);
      if (ia == index_of.end() || ib == index_of.end())
        throw InvalidInput(where() + ": bone refers to an unknown joint");
      int u = ia->second, v = ib->second;
      if (u == v) throw InvalidInput(where() + ": bone from a joint to itself");
      if (u > v) std::swap(u, v);
      if (!seen.emplace(u, v).second) throw InvalidInput(where() + ": repeated bone");
      edges.push_back({u, v});
    }
  }
  if (section == 0) throw IoError(path + ": no `#` line after the joints; not a TGF file");
  SkeletonGraph g;
  g.positions.resize(static_cast<Eigen::Index>(joints.size()), 3);
  for (std::size_t i = 0; i < joints.size(); ++i)
    g.positions.row(static_cast<Eigen::Index>(i)) = joints[i].transpose();
  g.edges = std::move(edges);
  if (g.num_nodes() > 0 && (g.positions.colwise().maxCoeff() - g.positions.colwise().minCoeff()).maxCoeff() > 0.0)
    g.normalization = unit_cube_normalization(g.positions);
  return g;
}

}  // namespace skelsym
