#include "skelsym/backbone/backbone_report.h"

#include <fstream>
#include <iomanip>
#include <sstream>

#include <nlohmann/json.hpp>

#include "skelsym/core/exceptions.h"
#include "skelsym/io/atomic_file.h"
#include "skelsym/skeleton/skeleton_paths.h"

namespace skelsym {
namespace {

using json = nlohmann::ordered_json;  // keys in insertion order: the schema's order

json point(const SkeletonGraph& g, int node) {
  return json::array({g.positions(node, 0), g.positions(node, 1), g.positions(node, 2)});
}

json points(const SkeletonGraph& g, const std::vector<int>& nodes) {
  json a = json::array();
  for (const int n : nodes) a.push_back(point(g, n));
  return a;
}

Vec3 to_vec(const json& j) {
  if (!j.is_array() || j.size() != 3) throw InvalidInput("a point must be [x, y, z]");
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

}  // namespace

void write_backbone_report(const std::string& path, const BackboneResult& r,
                           const BackboneOptions& options, const BackboneReportInfo& info) {
  const SkeletonGraph& g = r.skeleton;
  json doc;
  doc["format"] = "skelsym-backbone";
  doc["version"] = 1;
  doc["source"] = {{"mesh", info.mesh_path}, {"skeleton", info.skeleton_path}, {"generator", info.generator}};
  doc["backbone"] = {{"nodes", r.path}, {"points", points(g, r.path)}, {"length", path_length(g, r.path)}};
  json pairs = json::array();
  for (const auto& p : r.pairs)
    pairs.push_back({{"a", point(g, p.a_node)}, {"b", point(g, p.b_node)}, {"a_node", p.a_node},
                     {"b_node", p.b_node}, {"affinity", p.affinity}});
  doc["pairs"] = pairs;
  doc["self"] = points(g, r.self_nodes);
  doc["self_nodes"] = r.self_nodes;
  doc["score"] = r.score;
  doc["J"] = r.J;
  doc["penalty"] = r.penalty;
  doc["confident"] = r.confident;
  doc["margin"] = r.margin;
  doc["tie_broken"] = r.tie_broken;
  doc["warnings"] = r.warnings;
  doc["candidates_evaluated"] = r.candidates_evaluated;
  doc["key_nodes"] = r.key_nodes;
  doc["solver"] = r.solver;
  doc["search"] = r.search;
  doc["seed"] = info.seed;
  json top = json::array();
  for (const auto& c : r.top)
    top.push_back({{"nodes", c.path}, {"ends", json::array({point(g, c.path.front()), point(g, c.path.back())})},
                   {"score", c.score}, {"J", c.J}, {"penalty", c.penalty}, {"pairs", c.pairs}});
  doc["top"] = top;
  doc["skeleton"] = {{"nodes", g.num_nodes()}, {"contracted_inner_branches", r.contracted_branches},
                     {"star_junctions", r.star_junctions}};
  const auto& a = options.affinity;
  doc["options"] = {{"sigma_b", a.sigma_b}, {"sigma_l", a.sigma_l}, {"sigma_s", a.sigma_s},
                    {"sigma_d", a.sigma_d}, {"self_affinity", a.self_affinity}, {"knn", a.knn},
                    {"max_stem", a.max_stem}, {"sigma_r", a.sigma_r}, {"profile_bins", a.profile_bins},
                    {"max_sdf_relative_difference", a.max_sdf_relative_difference},
                    {"star_min_branches", a.star_min_branches}, {"star_flatness", a.star_flatness},
                    {"star_exit_radii", a.star_exit_radii}, {"star_tie_degrees", a.star_tie_degrees},
                    {"sigma_p", options.score.sigma_p}, {"segment_length", options.score.segment_length},
                    {"population", options.genetic.population}, {"generations", options.genetic.generations},
                    {"contract_inner_branches", options.contract_inner_branches},
                    {"weak_margin", options.weak_margin}, {"tie_break_sigma_o", options.tie_break_sigma_o}};
  json seconds = {{"prepare", r.seconds.prepare}, {"search", r.seconds.search}, {"backbone", r.seconds.total}};
  for (const auto& [k, v] : info.seconds) seconds[k] = v;
  doc["seconds"] = seconds;
  write_file_atomically(path, [&](std::ostream& out) { out << doc.dump(2) << '\n'; }, false);
}

BackboneReport read_backbone_report(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError(path + ": cannot open file");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const std::exception& e) {
    throw IoError(path + ": not valid JSON (" + e.what() + ")");
  }
  try {
    if (doc.value("format", "") != "skelsym-backbone") throw IoError(path + ": not a skelsym backbone report");
    BackboneReport r;
    r.backbone_nodes = doc.at("backbone").at("nodes").get<std::vector<int>>();
    for (const auto& p : doc.at("backbone").at("points")) r.backbone_points.push_back(to_vec(p));
    if (r.backbone_nodes.size() != r.backbone_points.size() || r.backbone_nodes.empty())
      throw InvalidInput(path + ": backbone nodes and points disagree");
    for (const auto& p : doc.at("pairs")) {
      r.pairs.push_back({p.at("a_node").get<int>(), p.at("b_node").get<int>(), p.at("affinity").get<double>()});
      r.pair_points.push_back({to_vec(p.at("a")), to_vec(p.at("b"))});
    }
    r.self_nodes = doc.value("self_nodes", std::vector<int>{});
    r.score = doc.at("score").get<double>();
    r.confident = doc.value("confident", true);
    r.warnings = doc.value("warnings", std::vector<std::string>{});
    return r;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InvalidInput(path + ": malformed backbone report (" + e.what() + ")");
  }
}

void write_backbone_obj(const std::string& path, const BackboneResult& r) {
  const SkeletonGraph& g = r.skeleton;
  write_file_atomically(
      path,
      [&](std::ostream& out) {
        out << "# skelsym backbone: " << g.num_nodes() << " skeleton nodes; groups skeleton, backbone, pairs\n";
        out << std::setprecision(17);
        for (int i = 0; i < g.num_nodes(); ++i)
          out << "v " << g.positions(i, 0) << ' ' << g.positions(i, 1) << ' ' << g.positions(i, 2) << '\n';
        out << "g skeleton\n";
        for (const auto& e : g.edges) out << "l " << e[0] + 1 << ' ' << e[1] + 1 << '\n';
        out << "g backbone\nl";
        for (const int n : r.path) out << ' ' << n + 1;
        out << "\ng pairs\n";
        for (const auto& p : r.pairs) out << "l " << p.a_node + 1 << ' ' << p.b_node + 1 << '\n';
      },
      false);
}

}  // namespace skelsym
