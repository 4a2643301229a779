#include "skelsym/skeleton/extract_skeleton.h"

#include <algorithm>
#include <cmath>

#include "skelsym/core/exceptions.h"
#include "skelsym/core/stopwatch.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/skeleton/key_graph.h"

namespace skelsym {
namespace {

// Regroups the contracted mesh's correspondence (node -> contracted-mesh vertices) into
// node -> input vertices. `contracted_of_input[v]` is the contracted-mesh vertex standing for
// input vertex v, or -1.
void map_samples_to_input(SkeletonGraph& g, const std::vector<int>& contracted_of_input,
                          int contracted_vertices, std::vector<int>& unmapped) {
  std::vector<int> node_of(static_cast<std::size_t>(contracted_vertices), -1);
  for (int n = 0; n < g.num_nodes(); ++n)
    for (const int v : g.samples[static_cast<std::size_t>(n)]) node_of[static_cast<std::size_t>(v)] = n;
  std::vector<std::vector<int>> samples(static_cast<std::size_t>(g.num_nodes()));
  for (std::size_t v = 0; v < contracted_of_input.size(); ++v) {
    const int c = contracted_of_input[v];
    const int n = c < 0 ? -1 : node_of[static_cast<std::size_t>(c)];
    if (n < 0)
      unmapped.push_back(static_cast<int>(v));
    else
      samples[static_cast<std::size_t>(n)].push_back(static_cast<int>(v));  // ascending v
  }
  g.samples = std::move(samples);
}

void recompute_radius(SkeletonGraph& g, const MatX3d& V) {
  g.radius.resize(g.num_nodes());
  for (int i = 0; i < g.num_nodes(); ++i) {
    const auto& s = g.samples[static_cast<std::size_t>(i)];
    double sum = 0.0;
    for (const int v : s) sum += (V.row(v) - g.positions.row(i)).norm();
    g.radius(i) = s.empty() ? 0.0 : sum / static_cast<double>(s.size());
  }
}

// Mean SDF over the tip region of each end node's branch, computed on `surface` (the
// repaired, closed mesh) whose vertex ids relate to the input through `surface_of_input`.
void end_node_sdf(SkeletonGraph& g, const SurfaceMesh& surface,
                  const std::vector<int>& surface_of_input,
                  const SkeletonExtractionOptions& options) {
  const KeyGraph kg = key_graph(g);
  g.sdf = Eigen::VectorXd::Constant(g.num_nodes(), std::nan(""));

  std::vector<std::vector<int>> faces_of_vertex(static_cast<std::size_t>(surface.num_vertices()));
  for (int f = 0; f < surface.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) faces_of_vertex[static_cast<std::size_t>(surface.F(f, k))].push_back(f);

  std::vector<int> all_faces;
  std::vector<std::pair<int, std::pair<std::size_t, std::size_t>>> ranges;  // node, [begin, end)
  std::vector<char> taken(static_cast<std::size_t>(surface.num_faces()), 0);
  for (const Branch& b : kg.branches) {
    for (int side = 0; side < 2; ++side) {
      const bool from_is_end = side == 0;
      const int tip = from_is_end ? b.from : b.to;
      if (std::find(kg.end_nodes.begin(), kg.end_nodes.end(), tip) == kg.end_nodes.end()) continue;
      if (!std::isnan(g.sdf(tip)) || std::any_of(ranges.begin(), ranges.end(),
                                                  [&](const auto& r) { return r.first == tip; }))
        continue;
      // Nodes from the tip inwards up to sdf_tip_fraction of the branch length (at least two).
      std::vector<int> nodes = b.nodes;
      if (!from_is_end) std::reverse(nodes.begin(), nodes.end());
      std::vector<int> region{nodes[0]};
      double walked = 0.0;
      for (std::size_t k = 1; k < nodes.size(); ++k) {
        walked += (g.positions.row(nodes[k]) - g.positions.row(nodes[k - 1])).norm();
        if (k > 1 && walked > options.sdf_tip_fraction * b.length) break;
        region.push_back(nodes[k]);
      }
      std::vector<int> faces;
      for (const int n : region)
        for (const int v : g.samples[static_cast<std::size_t>(n)]) {
          const int s = surface_of_input[static_cast<std::size_t>(v)];
          if (s < 0) continue;
          for (const int f : faces_of_vertex[static_cast<std::size_t>(s)])
            if (!taken[static_cast<std::size_t>(f)]) {
              taken[static_cast<std::size_t>(f)] = 1;
              faces.push_back(f);
            }
        }
      for (const int f : faces) taken[static_cast<std::size_t>(f)] = 0;
      std::sort(faces.begin(), faces.end());
      // Evenly spaced subsample: deterministic, and spread over the whole region.
      const std::size_t keep = std::min<std::size_t>(faces.size(), static_cast<std::size_t>(std::max(1, options.sdf_max_faces)));
      const std::size_t begin = all_faces.size();
      for (std::size_t k = 0; k < keep; ++k) all_faces.push_back(faces[k * faces.size() / keep]);
      ranges.push_back({tip, {begin, all_faces.size()}});
    }
  }
  const Eigen::VectorXd values = shape_diameter(surface, all_faces, options.sdf);
  for (const auto& [node, range] : ranges) {
    double sum = 0.0;
    int count = 0;
    for (std::size_t k = range.first; k < range.second; ++k)
      if (std::isfinite(values(static_cast<Eigen::Index>(k)))) {
        sum += values(static_cast<Eigen::Index>(k));
        ++count;
      }
    if (count > 0) g.sdf(node) = sum / count;
  }
}

}  // namespace

SkeletonExtractionResult extract_skeleton(const SurfaceMesh& mesh,
                                          const SkeletonExtractionOptions& options,
                                          const std::string& name) {
  Stopwatch total;
  SkeletonExtractionResult result;
  // Options of the steps after the contraction are checked before it, so that a typo does
  // not cost a contraction first.
  check_prune_options(options.prune);
  check_fork_options(options.forks);

  Stopwatch clock;
  report_progress(options.progress, "check", 0.0);
  validate_mesh(mesh, name);
  result.input_check = check_mesh(mesh);
  result.seconds.check = clock.seconds();

  clock.restart();
  SurfaceMesh work = mesh;
  RepairOptions repair_options = options.repair;
  if (!repair_options.progress) repair_options.progress = options.progress;
  result.repair = repair_for_skeleton(work, repair_options, name);
  result.seconds.repair = clock.seconds();

  // contracted_of_input: input vertex -> vertex of the mesh MCF runs on.
  std::vector<int> surface_of_input = result.repair.from_input_vertex;
  std::vector<int> contracted_of_input = surface_of_input;
  const SurfaceMesh* contracted = &work;
  DecimateResult proxy;
  if (options.proxy_above_faces > 0 && work.num_faces() > options.proxy_above_faces &&
      options.proxy.target_faces < work.num_faces()) {
    clock.restart();
    report_progress(options.progress, "decimate", 0.0);
    proxy = decimate(work, options.proxy);
    // Only a closed proxy is safe to contract; otherwise fall back to the full mesh.
    if (check_mesh(proxy.proxy).closed) {
      result.used_proxy = true;
      contracted = &proxy.proxy;
      for (int& c : contracted_of_input)
        if (c >= 0) c = proxy.input_to_proxy[static_cast<std::size_t>(c)];
    }
    report_progress(options.progress, "decimate", 1.0);
    result.seconds.decimate = clock.seconds();
  }
  result.contracted_faces = contracted->num_faces();

  clock.restart();
  McfOptions mcf_options = options.mcf;
  if (!mcf_options.progress) mcf_options.progress = options.progress;
  McfResult mcf = mcf_skeleton(*contracted, mcf_options);
  result.mcf_iterations = mcf.iterations;
  result.mcf_converged = mcf.converged;
  result.skeleton = std::move(mcf.skeleton);
  SkeletonGraph& g = result.skeleton;
  map_samples_to_input(g, contracted_of_input, contracted->num_vertices(), result.unmapped_vertices);
  recompute_radius(g, mesh.V);
  g.normalization = unit_cube_normalization(mesh.V);
  result.seconds.skeleton = clock.seconds();

  clock.restart();
  report_progress(options.progress, "prune", 0.0);
  result.raw_end_nodes = static_cast<int>(key_graph(g).end_nodes.size());
  result.prune = prune_short_branches(g, options.prune);
  recompute_radius(g, mesh.V);  // pruned spurs' vertices now belong to their junctions
  result.forks = collapse_end_forks(g, mesh.V, options.forks);
  if (!result.forks.removed_nodes.empty()) recompute_radius(g, mesh.V);
  report_progress(options.progress, "prune", 1.0);
  result.seconds.prune = clock.seconds();

  if (options.compute_sdf) {
    clock.restart();
    report_progress(options.progress, "sdf", 0.0);
    end_node_sdf(g, work, surface_of_input, options);
    report_progress(options.progress, "sdf", 1.0);
    result.seconds.sdf = clock.seconds();
  }
  result.seconds.total = total.seconds();
  return result;
}

}  // namespace skelsym
