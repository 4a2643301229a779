// skelsym-skeleton: curve skeleton of a triangle mesh, written as OBJ polylines plus JSON.
#include <cctype>
#include <cstdio>
#include <string>

#include "skelsym/core/stopwatch.h"
#include "skelsym/core/version.h"
#include "skelsym/io/atomic_file.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/io/skeleton_io.h"
#include "skelsym/skeleton/extract_skeleton.h"
#include "skelsym/skeleton/key_graph.h"
#include "tool_common.h"

int main(int argc, char** argv) {
  using namespace skelsym;
  CLI::App app{
      "Extracts the curve skeleton of a triangle mesh (OBJ, OFF, PLY, STL, MEDIT .mesh) by mean "
      "curvature flow, prunes short branches and computes the shape diameter at end nodes.\n"
      "Writes the skeleton as OBJ polylines (-o) and, with --json, everything else.",
      "skelsym-skeleton"};
  tool::add_version_flag(app);
  SkeletonExtractionOptions opt;
  std::string input, out_obj, out_json;
  bool quiet = false;
  app.add_option("input", input, "input mesh")->required();
  // -o writes OBJ polylines whatever the name says; a .json name is almost surely meant for
  // --json, and writing OBJ text into it would only fail later, in the next tool.
  const CLI::Validator not_json(
      [](std::string& path) -> std::string {
        std::string ext = path.size() >= 5 ? path.substr(path.size() - 5) : "";
        for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        return ext == ".json" ? "-o writes OBJ polylines; give the skeleton document with --json" : "";
      },
      "", "not .json");
  app.add_option("-o,--output", out_obj, "skeleton polylines (.obj)")->required()->check(not_json);
  app.add_option("--json", out_json, "skeleton document (.json): nodes, samples, SDF, key graph");
  app.add_flag("-q,--quiet", quiet, "print errors only");

  auto* rep = app.add_option_group("Repair", "what may be repaired before contraction");
  rep->add_flag("--largest-component", opt.repair.keep_largest_component,
                "keep the largest connected component instead of failing on several");
  rep->add_flag("!--no-fill-holes", opt.repair.fill_holes, "fail on open meshes instead of filling holes");
  rep->add_option("--max-hole", opt.repair.max_hole_diameter,
                  "largest hole to fill, fraction of the bounding-box diagonal")->capture_default_str();
  rep->add_option("--remesh", opt.repair.remesh_edge_length,
                  "isotropic remeshing edge length (fraction of diagonal) for very coarse meshes; 0 = off")
      ->capture_default_str();

  auto* mcf = app.add_option_group("Contraction", "mean curvature flow (Tagliasacchi et al. 2012)");
  mcf->add_option("--w-h", opt.mcf.w_H, "ω_H quality/speed trade-off")->capture_default_str();
  mcf->add_option("--w-m", opt.mcf.w_M, "ω_P medial-centering trade-off")->capture_default_str();
  mcf->add_option("--max-iterations", opt.mcf.max_iterations, "contraction iterations at most")
      ->capture_default_str();
  mcf->add_option("--min-edge-length", opt.mcf.min_edge_length,
                  "collapse edges shorter than this fraction of the diagonal")->capture_default_str();
  tool::add_proxy_options(*mcf, opt);

  auto* pr = app.add_option_group("Pruning", "removal of short end branches, then collapse of end forks");
  pr->add_option("--prune-length", opt.prune.min_branch_length,
                 "remove end branches shorter than this fraction of the skeleton's diagonal (0 = off)")
      ->capture_default_str();
  pr->add_option("--prune-above-end-nodes", opt.prune.only_above_end_nodes,
                 "prune only when there are more end nodes than this (paper: 50; 0 = always)")
      ->capture_default_str();
  tool::add_fork_options(*pr, opt.forks);

  auto* sd = app.add_option_group("SDF", "shape diameter function at end nodes");
  bool no_sdf = false;
  sd->add_flag("--no-sdf", no_sdf, "skip the SDF");
  sd->add_option("--sdf-rays", opt.sdf.rays, "rays per face")->capture_default_str();
  sd->add_option("--sdf-cone-deg", opt.sdf.cone_angle_deg, "cone opening angle, degrees")->capture_default_str();
  sd->add_option("--sdf-tip-fraction", opt.sdf_tip_fraction,
                 "end-node region: this fraction of its branch from the tip")->capture_default_str();

  return tool::run(app, argc, argv, [&] {
    ensure_not_same_file(out_obj, input);
    if (!out_json.empty()) {
      ensure_not_same_file(out_json, input);
      ensure_not_same_file(out_json, out_obj);
    }
    opt.compute_sdf = !no_sdf;
    opt.progress = tool::stderr_progress(app.get_name(), quiet);

    Stopwatch io_clock;
    MeshReadReport read_report;
    const SurfaceMesh mesh = read_mesh(input, {}, &read_report);
    const double read_seconds = io_clock.seconds();
    const SkeletonExtractionResult r = extract_skeleton(mesh, opt, input);

    io_clock.restart();
    SkeletonFileInfo info;
    info.source_path = input;
    info.source_vertices = mesh.num_vertices();
    info.generator = std::string("skelsym-skeleton ") + version();
    info.numbers = {{"source_faces", mesh.num_faces()},
                    {"mcf_iterations", r.mcf_iterations},
                    {"raw_end_nodes", r.raw_end_nodes},
                    {"collapsed_forks", static_cast<double>(r.forks.collapsed_junctions.size())},
                    {"unmapped_vertices", static_cast<double>(r.unmapped_vertices.size())}};
    info.strings = {{"contracted_mesh", r.used_proxy ? "decimated proxy" : "full mesh"}};
    if (out_json.empty())
      write_skeleton_obj(out_obj, r.skeleton);
    else
      write_skeleton(out_obj, out_json, r.skeleton, info);
    const double write_seconds = io_clock.seconds();

    if (!quiet) {
      for (const auto& w : read_report.warnings) std::fprintf(stderr, "skelsym-skeleton: %s\n", w.c_str());
      for (const auto& a : r.repair.actions) std::fprintf(stderr, "skelsym-skeleton: repair: %s\n", a.c_str());
      const KeyGraph kg = key_graph(r.skeleton);
      std::printf(
          "%s: %d vertices, %d faces | skeleton: %d nodes, %d key nodes (%d end nodes, %d junctions), "
          "%d loops%s | seconds: read %.2f, repair %.2f, decimate %.2f, skeleton %.2f, prune %.2f, "
          "sdf %.2f, write %.2f\n",
          input.c_str(), mesh.num_vertices(), mesh.num_faces(), r.skeleton.num_nodes(),
          kg.num_key_nodes(), static_cast<int>(kg.end_nodes.size()),
          static_cast<int>(kg.junctions.size()), kg.num_loops, r.used_proxy ? ", proxy" : "",
          read_seconds, r.seconds.repair, r.seconds.decimate, r.seconds.skeleton, r.seconds.prune,
          r.seconds.sdf, write_seconds);
    }
    return 0;
  });
}
