#include "skelsym/symmetrize/symmetrize_report.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "skelsym/io/atomic_file.h"

namespace skelsym {
namespace {

using json = nlohmann::ordered_json;

json point(const SkeletonGraph& g, int n) {
  return json::array({g.positions(n, 0), g.positions(n, 1), g.positions(n, 2)});
}

// NaN is not JSON: unknown values are written as null.
json number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

}  // namespace

void write_symmetrize_report(const std::string& path, const SymmetrizeResult& r, const SkeletonGraph& skeleton,
                             const SymmetrizeOptions& options, const SymmetrizeReportInfo& info) {
  const SkeletonCorrespondence& c = r.correspondence;
  json doc;
  doc["format"] = "skelsym-symmetrize";
  doc["version"] = 1;
  doc["source"] = {{"input", info.input_path},      {"output", info.output_path},
                   {"skeleton", info.skeleton_path}, {"backbone", info.backbone_path},
                   {"generator", info.generator}};
  doc["mode"] = info.mode;
  doc["seed"] = info.seed;
  json bb_points = json::array();
  for (const int n : c.backbone) bb_points.push_back(point(skeleton, n));
  doc["backbone"] = {{"nodes", c.backbone}, {"points", bb_points}};
  json pairs = json::array();
  for (const PairMeasure& m : r.pairs)
    pairs.push_back({{"a_node", m.a_node},
                     {"b_node", m.b_node},
                     {"a", point(skeleton, m.a_node)},
                     {"b", point(skeleton, m.b_node)},
                     {"length_before", {m.length_a_before, m.length_b_before}},
                     {"length_after", {m.length_a_after, m.length_b_after}},
                     {"sdf_before", {number(m.sdf_a_before), number(m.sdf_b_before)}},
                     {"sdf_after", {number(m.sdf_a_after), number(m.sdf_b_after)}}});
  doc["pairs"] = pairs;
  json edits = json::array();
  for (const SkeletonEdit& e : r.skeleton.edits) {
    if (e.kind == "move_join")
      edits.push_back({{"kind", e.kind}, {"pair", e.pair}, {"arc_before", {e.before_a, e.before_b}}, {"arc_after", e.after}});
    else
      edits.push_back({{"kind", e.kind}, {"pair", e.pair}, {"chain", e.chain},
                       {"length_before", {e.before_a, e.before_b}}, {"length_after", e.after}});
  }
  doc["edits"] = edits;
  json junctions = json::array();
  for (const auto& j : c.junction_pairs) junctions.push_back({j[0], j[1]});
  doc["correspondence"] = {{"chains", c.chains.size()}, {"junction_pairs", junctions},
                           {"unused_nodes", c.unused_nodes}};
  doc["vertices"] = {{"input", r.mesh.num_vertices()}, {"output", r.mesh.num_vertices()}};
  doc["vertex_map"] = nullptr;  // average mode keeps every vertex: output id = input id
  doc["bones"] = r.bones.bones.size();
  doc["constrained_vertices"] = r.constrained_vertices;
  doc["untangled_faces"] = r.untangled_faces;
  doc["involution_violation"] = r.involution_violation;
  doc["options"] = {{"w_L", options.laplacian.w_L},
                    {"bone_tolerance", options.bone_tolerance},
                    {"equalize_thickness", options.equalize_thickness},
                    {"radial_average", options.radial_average},
                    {"move_joins", options.edits.move_joins},
                    {"equalize_lengths", options.edits.equalize_lengths},
                    {"neighbours", options.neighbours},
                    {"normal_weight", options.normal_weight}};
  json seconds = {{"correspondence", r.seconds.correspondence}, {"skinning", r.seconds.skinning},
                  {"reflection", r.seconds.reflection},         {"deformation", r.seconds.deformation},
                  {"measures", r.seconds.measures},             {"symmetrize", r.seconds.total}};
  for (const auto& [k, v] : info.seconds) seconds[k] = v;
  doc["seconds"] = seconds;
  doc["warnings"] = r.warnings;
  doc["symmetric_map"] = r.symmetric_map;
  write_file_atomically(path, [&](std::ostream& out) { out << doc.dump(1) << '\n'; }, false);
}

}  // namespace skelsym
