// The report of copy mode: the schema of docs/symmetrize_report.md with mode "copy".
#include <cmath>

#include <nlohmann/json.hpp>

#include "skelsym/io/atomic_file.h"
#include "skelsym/symmetrize/symmetrize_report.h"

namespace skelsym {
namespace {

using json = nlohmann::ordered_json;

json point(const SkeletonGraph& g, int n) {
  if (n < 0 || n >= g.num_nodes()) return nullptr;
  return json::array({g.positions(n, 0), g.positions(n, 1), g.positions(n, 2)});
}

const char* source_name(CopySource s) {
  switch (s) {
    case CopySource::Left: return "left";
    case CopySource::Right: return "right";
    case CopySource::Auto: break;
  }
  return "auto";
}

}  // namespace

void write_copy_report(const std::string& path, const CopyResult& r, int input_vertices, const SkeletonGraph& skeleton,
                       const CopyOptions& options, const SymmetrizeReportInfo& info) {
  const SkeletonCorrespondence& c = r.correspondence;
  json doc;
  doc["format"] = "skelsym-symmetrize";
  doc["version"] = 1;
  doc["source"] = {{"input", info.input_path},      {"output", info.output_path},
                   {"skeleton", info.skeleton_path}, {"backbone", info.backbone_path},
                   {"generator", info.generator}};
  doc["mode"] = "copy";
  doc["seed"] = info.seed;
  json bb_points = json::array();
  for (const int n : c.backbone) bb_points.push_back(point(skeleton, n));
  doc["backbone"] = {{"nodes", c.backbone}, {"points", bb_points}};
  json pairs = json::array();
  for (const EndNodePair& p : c.pairs)
    pairs.push_back({{"a_node", p.a_node}, {"b_node", p.b_node}, {"a", point(skeleton, p.a_node)},
                     {"b", point(skeleton, p.b_node)}});
  doc["pairs"] = pairs;
  json copied = json::array();
  for (const CopiedBranch& b : r.copied)
    copied.push_back({{"kind", b.synthesized ? "synthesize" : "copy"},
                      {"pair", b.pair},
                      {"source_side", b.source_left ? "left" : "right"},
                      {"source_end", b.source_end},
                      {"target_end", b.target_end},
                      {"source_cut", b.source_cut},
                      {"target_cut", b.target_cut},
                      {"source_vertices", b.source_vertices},
                      {"removed_vertices", b.removed_vertices},
                      {"area", {b.source_area, b.target_area}},
                      {"length", {b.source_length, b.target_length}}});
  doc["copied"] = copied;
  json junctions = json::array();
  for (const auto& j : c.junction_pairs) junctions.push_back({j[0], j[1]});
  doc["correspondence"] = {{"chains", c.chains.size()}, {"junction_pairs", junctions},
                           {"unused_nodes", c.unused_nodes}};
  doc["vertices"] = {{"input", input_vertices}, {"output", r.mesh.num_vertices()}};
  doc["vertex_map_old_to_new"] = r.vertex_map_old_to_new;
  doc["options"] = {{"from", source_name(options.from)},
                    {"body_radius_factor", options.body_radius_factor},
                    {"cap_depth_radii", options.cap_depth_radii},
                    {"synthesize_missing", options.synthesize_missing},
                    {"min_lateral_fraction", options.min_lateral_fraction},
                    {"free_tip_radii", options.free_tip_radii}};
  json seconds = {{"correspondence", r.seconds.correspondence}, {"regions", r.seconds.regions},
                  {"surgery", r.seconds.surgery}, {"symmetrize", r.seconds.total}};
  for (const auto& [k, v] : info.seconds) seconds[k] = v;
  doc["seconds"] = seconds;
  doc["warnings"] = r.warnings;
  doc["symmetric_map"] = r.symmetric_map;
  write_file_atomically(path, [&](std::ostream& out) { out << doc.dump(1) << '\n'; }, false);
}

}  // namespace skelsym
