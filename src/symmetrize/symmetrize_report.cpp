#include "skelsym/symmetrize/symmetrize_report.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "skelsym/io/atomic_file.h"

namespace skelsym {
namespace {

using json = nlohmann::ordered_json;

json point(const SkeletonGraph& g, int n) {
  if (n < 0 || n >= g.num_nodes()) return nullptr;
  return json::array({g.positions(n, 0), g.positions(n, 1), g.positions(n, 2)});
}

// NaN is not JSON: unknown values are written as null.
json number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

const char* source_name(CopySource s) {
  switch (s) {
    case CopySource::Left: return "left";
    case CopySource::Right: return "right";
    case CopySource::Auto: break;
  }
  return "auto";
}

// What both modes' reports open with: format, sources, mode, seed and the backbone.
json report_head(const std::string& mode, const SkeletonCorrespondence& c, const SkeletonGraph& skeleton,
                 const SymmetrizeReportInfo& info) {
  json doc;
  doc["format"] = "skelsym-symmetrize";
  doc["version"] = 1;
  doc["source"] = {{"input", info.input_path},      {"output", info.output_path},
                   {"skeleton", info.skeleton_path}, {"backbone", info.backbone_path},
                   {"generator", info.generator}};
  doc["mode"] = mode;
  doc["seed"] = info.seed;
  json bb_points = json::array();
  for (const int n : c.backbone) bb_points.push_back(point(skeleton, n));
  doc["backbone"] = {{"nodes", c.backbone}, {"points", bb_points}};
  return doc;
}

json correspondence_json(const SkeletonCorrespondence& c) {
  json junctions = json::array();
  for (const auto& j : c.junction_pairs) junctions.push_back({j[0], j[1]});
  return {{"chains", c.chains.size()}, {"junction_pairs", junctions}, {"unused_nodes", c.unused_nodes}};
}

// What both close with: stage timings (the tool's own added), warnings, the symmetric map;
// then the file is written atomically.
void write_report_tail(const std::string& path, json& doc, json seconds, const SymmetrizeReportInfo& info,
                       const std::vector<std::string>& warnings, const std::vector<int>& symmetric_map) {
  for (const auto& [k, v] : info.seconds) seconds[k] = v;
  doc["seconds"] = seconds;
  std::vector<std::string> all = info.warnings;
  all.insert(all.end(), warnings.begin(), warnings.end());
  doc["warnings"] = all;
  doc["symmetric_map"] = symmetric_map;
  write_file_atomically(path, [&](std::ostream& out) { out << doc.dump(1) << '\n'; }, false);
}

}  // namespace

void write_symmetrize_report(const std::string& path, const SymmetrizeResult& r, const SkeletonGraph& skeleton,
                             const SymmetrizeOptions& options, const SymmetrizeReportInfo& info,
                             const ExtrinsicResult* extrinsic) {
  const SkeletonCorrespondence& c = r.correspondence;
  // With unused segments removed, node ids are those of the trimmed skeleton.
  const bool trimmed = !r.unused.removed.empty();
  const SkeletonGraph& sk = trimmed ? r.unused.skeleton : skeleton;
  json doc = report_head(info.mode, c, sk, info);
  json pairs = json::array();
  for (const PairMeasure& m : r.pairs)
    pairs.push_back({{"a_node", m.a_node},
                     {"b_node", m.b_node},
                     {"a", point(sk, m.a_node)},
                     {"b", point(sk, m.b_node)},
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
  doc["correspondence"] = correspondence_json(c);
  json removed = json::array();
  for (const RemovedSegment& u : r.unused.removed)
    removed.push_back({{"end_node", u.end_node}, {"tip", point(skeleton, u.end_node)}, {"cut_node", u.cut_node},
                       {"on_limb", u.on_limb}, {"removed_vertices", u.removed_vertices}, {"area", u.area},
                       {"length", u.length}});
  doc["removed_segments"] = removed;  // node ids and tips: the input skeleton's
  if (trimmed) {
    doc["vertices"] = {{"input", r.unused.vertex_map_old_to_new.size()}, {"output", r.mesh.num_vertices()}};
    doc["vertex_map"] = r.unused.vertex_map_old_to_new;  // per input vertex: output id, -1 removed
    doc["vertex_map_new_to_old"] = r.unused.vertex_map_new_to_old;
  } else {
    doc["vertices"] = {{"input", r.mesh.num_vertices()}, {"output", r.mesh.num_vertices()}};
    doc["vertex_map"] = nullptr;  // every vertex kept: output id = input id
  }
  doc["bones"] = r.bones.bones.size();
  doc["constrained_vertices"] = r.constrained_vertices;
  doc["untangled_faces"] = r.untangled_faces;
  doc["involution_violation"] = r.involution_violation;
  doc["implausible_partners"] = r.implausible_partners;
  doc["central_branches"] = r.central_branches;
  doc["mirrored_branches"] = r.mirrored_branches;
  if (options.refine_map)
    doc["map_refinement"] = {{"landmarks_sampled", r.map_landmarks_sampled},
                             {"landmarks_kept", r.map_landmarks_kept},
                             {"changed_vertices", r.map_refined_vertices}};
  doc["deformation_solver"] = r.laplacian.solver;
  doc["options"] = {{"w_L", options.laplacian.w_L},
                    {"bone_tolerance", options.bone_tolerance},
                    {"equalize_thickness", options.equalize_thickness},
                    {"radial_average", options.radial_average},
                    {"radial_only", options.radial_only},
                    {"chain_twist_steps", options.chain_twist_steps},
                    {"chain_shift_steps", options.chain_shift_steps},
                    {"chain_shift_max", options.chain_shift_max},
                    {"end_plane_steps", options.end_plane_steps},
                    {"end_plane_min_gain", options.end_plane_min_gain},
                    {"end_plane_near_best", options.end_plane_near_best},
                    {"body_plane_beyond_joins", options.body_plane_beyond_joins},
                    {"central_branch_ratio", options.central_branch_ratio},
                    {"centre_plane_spin_steps", options.centre_plane_spin_steps},
                    {"centre_plane_spin_deg", options.centre_plane_spin_deg},
                    {"body_plane_limb_root", options.body_plane_limb_root},
                    {"body_plane_limb_root_bands", options.body_plane_limb_root_bands},
                    {"chain_end_ratio", options.chain_end_ratio},
                    {"chain_end_rounds", options.chain_end_rounds},
                    {"chain_end_min_gain", options.chain_end_min_gain},
                    {"chain_end_fit_ratio", options.chain_end_fit_ratio},
                    {"chain_end_start_shift", options.chain_end_start_shift},
                    {"remove_unused", options.remove_unused},
                    {"move_joins", options.edits.move_joins},
                    {"equalize_lengths", options.edits.equalize_lengths},
                    {"neighbours", options.neighbours},
                    {"normal_weight", options.normal_weight},
                    {"pairing_rounds", options.pairing_rounds},
                    {"wide_pairing_rounds", options.wide_pairing_rounds},
                    {"augmenting_path_pairs", options.augmenting_path_pairs},
                    {"pair_swap_rounds", options.pair_swap_rounds},
                    {"far_pair_release", options.far_pair_release},
                    {"far_pair_edges", options.far_pair_edges},
                    {"max_involution_violation", options.max_involution_violation},
                    {"plausible_map", options.plausible_map}};
  json seconds = {{"unused", r.seconds.unused},
                  {"correspondence", r.seconds.correspondence},
                  {"skinning", r.seconds.skinning},
                  {"reflection", r.seconds.reflection},
                  {"deformation", r.seconds.deformation},
                  {"measures", r.seconds.measures},
                  {"map_refinement", r.seconds.map_refinement},
                  {"symmetrize", r.seconds.total}};
  if (extrinsic) {
    const ExtrinsicResult& e = *extrinsic;
    const Vec3& p = e.plane.point;  // input coordinates, like every point of the report
    doc["extrinsic"] = {{"plane", {{"point", {p.x(), p.y(), p.z()}},
                                   {"normal", {e.plane.normal.x(), e.plane.normal.y(), e.plane.normal.z()}}}},
                        {"mirror_error_before", e.mirror_error_before},
                        {"mirror_error_after", e.mirror_error_after},
                        {"rounds", e.rounds},
                        {"untangled_faces", e.untangled_faces}};
    seconds["extrinsic"] = e.seconds;
  }
  write_report_tail(path, doc, seconds, info, r.warnings, r.symmetric_map);
}

void write_copy_report(const std::string& path, const CopyResult& r, int input_vertices, const SkeletonGraph& skeleton,
                       const CopyOptions& options, const SymmetrizeReportInfo& info) {
  const SkeletonCorrespondence& c = r.correspondence;
  json doc = report_head("copy", c, skeleton, info);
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
  doc["correspondence"] = correspondence_json(c);
  doc["vertices"] = {{"input", input_vertices}, {"output", r.mesh.num_vertices()}};
  doc["vertex_map_old_to_new"] = r.vertex_map_old_to_new;
  doc["options"] = {{"from", source_name(options.from)},
                    {"body_radius_factor", options.body_radius_factor},
                    {"cap_depth_radii", options.cap_depth_radii},
                    {"synthesize_missing", options.synthesize_missing},
                    {"min_lateral_fraction", options.min_lateral_fraction},
                    {"free_tip_radii", options.free_tip_radii},
                    {"tangent_window_radii", options.tangent_window_radii},
                    {"torso_shift_radii", options.torso_shift_radii},
                    {"torso_trim", options.torso_trim},
                    {"repair_self_intersections", options.repair_self_intersections}};
  json seconds = {{"repair", r.seconds.repair},
                  {"correspondence", r.seconds.correspondence},
                  {"regions", r.seconds.regions},
                  {"surgery", r.seconds.surgery},
                  {"symmetrize", r.seconds.total}};
  write_report_tail(path, doc, seconds, info, r.warnings, r.symmetric_map);
}

}  // namespace skelsym
