// skelsym-symmetrize: skeleton → backbone → intrinsic symmetrization of a triangle mesh.
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "skelsym/backbone/backbone.h"
#include "skelsym/backbone/backbone_report.h"
#include "skelsym/core/exceptions.h"
#include "skelsym/core/stopwatch.h"
#include "skelsym/core/version.h"
#include "skelsym/io/atomic_file.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/io/skeleton_io.h"
#include "skelsym/skeleton/extract_skeleton.h"
#include "skelsym/symmetrize/copy_symmetrize.h"
#include "skelsym/symmetrize/extrinsic.h"
#include "skelsym/symmetrize/symmetrize.h"
#include "skelsym/symmetrize/symmetrize_report.h"
#include "tool_common.h"

namespace {

// A backbone report names skeleton nodes; make sure they are this skeleton's.
void check_report_fits(const skelsym::BackboneReport& b, const skelsym::SkeletonGraph& g, const std::string& path) {
  const double tol = 1e-9 * g.normalization.length_from_unit(1.0);
  auto fits = [&](int node, const skelsym::Vec3& p) {
    return node >= 0 && node < g.num_nodes() && (g.positions.row(node).transpose() - p).norm() <= tol;
  };
  for (std::size_t i = 0; i < b.backbone_nodes.size(); ++i)
    if (!fits(b.backbone_nodes[i], b.backbone_points[i]))
      throw skelsym::InvalidInput(path + ": the backbone report does not fit this skeleton (node " +
                                  std::to_string(b.backbone_nodes[i]) + ")");
  for (std::size_t i = 0; i < b.pairs.size(); ++i)
    if (!fits(b.pairs[i].a_node, b.pair_points[i][0]) || !fits(b.pairs[i].b_node, b.pair_points[i][1]))
      throw skelsym::InvalidInput(path + ": the backbone report's pairs do not fit this skeleton");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace skelsym;
  CLI::App app{
      "Restores the intrinsic reflection symmetry of an articulated shape (SIS §5): extracts the "
      "curve skeleton, finds the backbone and the left/right end-node pairs, symmetrizes the "
      "skeleton and deforms the surface to match, averaging the two sides; the output keeps the "
      "input's vertices (count and order), faces and attributes, unless unused segments (a lateral part with "
      "nothing at its mirror image, an extra branch on one limb of a pair) are removed with their surface "
      "(the report then maps old to new ids; --keep-unused keeps them). --mode copy instead replaces each "
      "limb by the mirror image of its partner and synthesizes a lateral limb whose partner is "
      "missing; vertex count changes (the report maps old to new ids) and attributes are dropped.",
      "skelsym-symmetrize"};
  tool::add_version_flag(app);
  std::string input, output, skeleton_path, backbone_path, report_path, skeleton_out, mode = "average", from = "auto";
  bool quiet = false, extrinsic = false;
  int steps = 0;
  skelsym::ExtrinsicOptions eopt;
  SymmetrizeOptions opt;
  CopyOptions copt;
  BackboneOptions bopt = BackboneOptions::recommended();
  SkeletonExtractionOptions sk;
  app.add_option("input", input, "input mesh (OBJ, OFF, PLY, STL)")->required();
  app.add_option("-o,--output", output, "symmetrized mesh; format from the extension")->required();
  app.add_option("--seed", bopt.genetic.seed, "seed of the genetic backbone search")->capture_default_str();
  app.add_option("--skeleton", skeleton_path, "skeleton JSON from skelsym-skeleton (default: extract it)");
  app.add_option("--backbone", backbone_path, "backbone report from skelsym-backbone (needs --skeleton)");
  app.add_option("--report", report_path, "symmetrization report (.json), with the symmetric vertex map");
  app.add_option("--skeleton-out", skeleton_out, "symmetrized skeleton (.json; an .obj is written beside it)");
  app.add_option("--mode", mode, "average (SIS §5) or copy (limb by limb from one side)")->capture_default_str()
      ->check(CLI::IsMember({"average", "copy"}));
  app.add_flag("-q,--quiet", quiet, "print errors only");
  int threads = 0;
  app.add_option("--threads", threads,
                 "worker threads (0 = all hardware threads); the output is the same for any count")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  auto* sg = app.add_option_group("Symmetrization", "SIS §5");
  sg->add_option("--w-l", opt.laplacian.w_L, "w_L, weight of the Laplacian coordinates (Eq. 4)")->capture_default_str();
  sg->add_option("--bone-tolerance", opt.bone_tolerance, "RDP tolerance of the bones, unit-cube units")
      ->capture_default_str();
  sg->add_flag("!--no-thickness", opt.equalize_thickness, "do not average the thickness of partner bones");
  sg->add_flag("!--no-move-joins", opt.edits.move_joins, "keep the joining nodes where they are");
  sg->add_flag("!--keep-unused", opt.remove_unused,
               "keep unused segments (a lateral part with no partner, an extra branch on one limb) instead "
               "of removing them with their surface");
  sg->add_option("--central-branch-ratio", opt.central_branch_ratio,
                 "give an unpaired branch off the backbone the mirror plane where it joins: as a "
                 "centre part (a snout beside the head's end) when its reflection lands within "
                 "this x its spread of itself, else only when the reflection lands on the surface "
                 "(0 = neither; docs/symmetrize.md)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  sg->add_flag("--skeleton-only", opt.skeleton_only, "skinning only, no Laplacian averaging");
  sg->add_flag(
      "--refine-map", opt.refine_map,
      "refine the reported symmetric map by geodesic consistency (better on posed shapes; "
      "costs more than the rest of the symmetrization; skipped above --refine-map-max-vertices, "
      "docs/symmetrize.md)");
  sg->add_flag(
      "--plausible-map", opt.plausible_map,
      "report plausible pairs only: a vertex with no partner near its mirror image keeps that "
      "image one way instead of a far mutual partner (more accurate; further from an involution "
      "where the sides are sampled differently, docs/symmetrize.md)");
  sg->add_option("--max-involution-violation", opt.max_involution_violation,
                 "while more than this fraction of the vertices has no mutual partner in the "
                 "reported map, pair the left-overs with each other, however far (0 = a full "
                 "involution; 1 = never; ignored with --plausible-map, docs/symmetrize.md)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  sg->add_option("--far-pair-release", opt.far_pair_release,
                 "vertices whose reported partner lies more than 2 edges from their mirror image "
                 "take their nearest image one way instead, the farthest first, while at most this "
                 "fraction of the vertices is then without a mutual partner (never more than "
                 "--max-involution-violation; 0 = off, docs/symmetrize.md)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  sg->add_option("--refine-map-max-vertices", opt.refine_map_max_vertices,
                 "the largest mesh --refine-map runs on (a warning above)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  sg->add_flag("!--plain-average", opt.radial_average,
               "average the two sides' positions plainly (the paper), not radially about the bone");
  auto* xg = app.add_option_group("Extrinsic", "after averaging: straighten the pose into a plane symmetry (SIS Figs. 1, 9)");
  xg->add_flag("--extrinsic", extrinsic, "also straighten the pose so that the reflection becomes a mirror plane");
  xg->add_option("--extrinsic-rounds", eopt.rounds, "rounds of plane fit and straightening")->capture_default_str();
  xg->add_option("--steps", steps,
                 "also write N gradual in-between meshes OUT.stepK.EXT (K = 1..N), input to result")
      ->check(CLI::Range(0, 1000));
  auto* cg = app.add_option_group("Copy mode", "--mode copy (docs/symmetrize.md)");
  cg->add_option("--from", from,
                 "side copied: left (+x for a model mirrored about x = 0), right, or auto (per limb pair "
                 "the one with more end nodes, then the larger surface)")
      ->capture_default_str()
      ->check(CLI::IsMember({"left", "right", "auto"}));
  cg->add_flag("!--no-synthesize", copt.synthesize_missing, "do not synthesize a lateral limb whose partner is missing");
  cg->add_flag("!--no-repair", copt.repair_self_intersections,
               "do not repair a self-intersecting input before copying (then a limb is copied only "
               "where the body "
               "without it does not intersect itself)");
  auto* ex = app.add_option_group("Skeleton", "when the skeleton is extracted here (see skelsym-skeleton)");
  ex->add_flag("--largest-component", sk.repair.keep_largest_component, "keep the largest component");
  ex->add_option("--prune-length", sk.prune.min_branch_length, "prune end branches shorter than this")
      ->capture_default_str();
  tool::add_fork_options(*ex, sk.forks);
  tool::add_proxy_options(*ex, sk);

  return tool::run(app, argc, argv, [&] {
    const bool copy = mode == "copy";
    if (!copy &&
        (app.count("--from") > 0 || !copt.synthesize_missing || !copt.repair_self_intersections))
      throw InvalidInput("--from, --no-synthesize and --no-repair need --mode copy");
    if (copy && !skeleton_out.empty())
      throw InvalidInput("--skeleton-out is for average mode (copy mode does not edit the skeleton)");
    copt.from = parse_copy_source(from);
    if (copy && (extrinsic || steps > 0)) throw InvalidInput("--extrinsic and --steps are for average mode");
    if (copy && opt.refine_map) throw InvalidInput("--refine-map is for average mode");
    if (copy && opt.plausible_map) throw InvalidInput("--plausible-map is for average mode");
    if (copy && app.count("--max-involution-violation") > 0)
      throw InvalidInput("--max-involution-violation is for average mode");
    if (copy && app.count("--far-pair-release") > 0)
      throw InvalidInput("--far-pair-release is for average mode");
    if (copy && app.count("--central-branch-ratio") > 0)
      throw InvalidInput("--central-branch-ratio is for average mode");
    if (!(eopt.rounds >= 1)) throw InvalidInput("--extrinsic-rounds must be at least 1");
    // OUT.stepK.EXT for K = 1..steps (zero-padded to a common width).
    auto step_path = [&](int k) {
      const auto dot = output.rfind('.');
      const auto slash = output.find_last_of('/');
      const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash);
      const std::string stem = has_ext ? output.substr(0, dot) : output, ext = has_ext ? output.substr(dot) : "";
      std::string num = std::to_string(k);
      while (num.size() < std::to_string(steps).size()) num = "0" + num;
      return stem + ".step" + num + ext;
    };
    for (int k = 1; k <= steps; ++k) ensure_not_same_file(step_path(k), input);
    if (!backbone_path.empty() && skeleton_path.empty())
      throw InvalidInput("--backbone needs --skeleton (the report names that skeleton's nodes)");
    for (const std::string& out : {output, report_path, skeleton_out}) {
      if (out.empty()) continue;
      ensure_not_same_file(out, input);
      if (!skeleton_path.empty()) ensure_not_same_file(out, skeleton_path);
      if (!backbone_path.empty()) ensure_not_same_file(out, backbone_path);
    }
    opt.threads = bopt.threads = sk.sdf.threads = threads;
    const auto progress = tool::stderr_progress(app.get_name(), quiet);
    sk.progress = progress;
    opt.progress = progress;
    Stopwatch clock;
    const SurfaceMesh mesh = read_mesh(input);
    const double read_seconds = clock.seconds();
    clock.restart();
    SkeletonGraph skeleton;
    bool proxy_skeleton = false;  // contracted on a decimated proxy (docs/skeleton.md)
    if (skeleton_path.empty()) {
      SkeletonExtractionResult extracted = extract_skeleton(mesh, sk, input);
      skeleton = std::move(extracted.skeleton);
      proxy_skeleton = extracted.used_proxy;
    } else {
      SkeletonFile file = read_skeleton_file(skeleton_path);
      if (file.info.source_vertices >= 0 && file.info.source_vertices != mesh.num_vertices())
        throw InvalidInput(skeleton_path + ": skeleton of a mesh with " + std::to_string(file.info.source_vertices) +
                           " vertices, but " + input + " has " + std::to_string(mesh.num_vertices()));
      skeleton = std::move(file.skeleton);
    }
    const double skeleton_seconds = clock.seconds();
    clock.restart();
    std::vector<int> backbone;
    std::vector<EndNodePair> pairs;
    bool confident = true, tie_broken = false;
    // The backbone detection's warnings (a looped skeleton, a narrow margin, unpaired end
    // nodes), detected here or read from its report, go to stderr and into the report with
    // the symmetrization's own.
    std::vector<std::string> backbone_warnings, stage_warnings;
    if (backbone_path.empty()) {
      const BackboneResult b = detect_backbone(skeleton, bopt);
      backbone = b.path, pairs = b.pairs, confident = b.confident, tie_broken = b.tie_broken;
      backbone_warnings = b.warnings;
      skeleton = b.skeleton;  // the skeleton the ids refer to
    } else {
      const BackboneReport b = read_backbone_report(backbone_path);
      check_report_fits(b, skeleton, backbone_path);
      backbone = b.backbone_nodes, pairs = b.pairs, confident = b.confident;
      backbone_warnings = b.warnings;
    }
    for (const auto& w : backbone_warnings) stage_warnings.push_back("backbone: " + w);
    // A proxy's skeleton can mislead the backbone (a 20k-face proxy's did on the armadillos,
    // always flagged weak; docs/benchmarks.md): say how to get the full mesh's.
    if (!confident)
      stage_warnings.insert(
          stage_warnings.begin(),
          std::string("the backbone detection was weak") +
              (tie_broken ? "; decided by the roots' mirror consistency (docs/backbone.md)" : "") +
              (proxy_skeleton ? " (on a decimated proxy's skeleton; --proxy-above-faces 0 "
                                "contracts the full mesh)"
                              : ""));
    const double backbone_seconds = clock.seconds();
    // What both modes report and print beside their own results.
    auto report_info = [&](double write_seconds) {
      SymmetrizeReportInfo info;
      info.input_path = input, info.output_path = output;
      info.skeleton_path = skeleton_path, info.backbone_path = backbone_path;
      info.generator = std::string("skelsym-symmetrize ") + version();
      info.seed = bopt.genetic.seed;
      info.mode = mode;
      info.seconds = {{"read", read_seconds}, {"skeleton", skeleton_seconds}, {"backbone", backbone_seconds},
                      {"write", write_seconds}};
      info.warnings = stage_warnings;
      return info;
    };
    auto print_warnings = [&](const std::vector<std::string>& warnings, const MeshWriteReport& wr) {
      for (const auto& w : stage_warnings)
        std::fprintf(stderr, "skelsym-symmetrize: warning: %s\n", w.c_str());
      for (const auto& w : warnings)
        std::fprintf(stderr, "skelsym-symmetrize: warning: %s\n", w.c_str());
      for (const auto& w : wr.warnings)
        std::fprintf(stderr, "skelsym-symmetrize: warning: %s\n", w.c_str());
    };
    if (copy) {
      copt.progress = progress;
      const CopyResult cr = copy_symmetrize(mesh, skeleton, backbone, pairs, copt);
      clock.restart();
      MeshWriteReport wr;
      write_mesh(output, cr.mesh, {}, &wr);
      const double write_seconds = clock.seconds();
      if (!report_path.empty()) {
        write_copy_report(report_path, cr, mesh.num_vertices(), skeleton, copt, report_info(write_seconds));
      }
      if (!quiet) {
        print_warnings(cr.warnings, wr);
        int synthesized = 0;
        for (const auto& b : cr.copied) synthesized += b.synthesized ? 1 : 0;
        std::printf("%s: copy mode, %zu limbs copied (%d synthesized), %d -> %d vertices | seconds: skeleton "
                    "%.2f%s, backbone %.2f, copy %.2f\n",
                    output.c_str(), cr.copied.size(), synthesized, mesh.num_vertices(), cr.mesh.num_vertices(),
                    skeleton_seconds, proxy_skeleton ? " (proxy)" : "", backbone_seconds, cr.seconds.total);
      }
      return 0;
    }
    const SymmetrizeResult r = symmetrize(mesh, skeleton, backbone, pairs, opt);
    ExtrinsicResult er;
    if (extrinsic) er = extrinsic_symmetrize(r.mesh, r.symmetric_map, r.skeleton.skeleton, r.bones, eopt);
    const SurfaceMesh& result_mesh = extrinsic ? er.mesh : r.mesh;
    clock.restart();
    MeshWriteReport wr;
    write_mesh(output, result_mesh, {}, &wr);
    // In-between meshes: linear in the vertex positions, through the intrinsic result when
    // the extrinsic step follows (the first half of the steps average, the second straighten).
    // With unused segments removed, the sequence starts from the trimmed input.
    const MatX3d& start = r.unused.removed.empty() ? mesh.V : r.unused.mesh.V;
    for (int k = 1; k <= steps; ++k) {
      const double t = static_cast<double>(k) / (steps + 1);
      SurfaceMesh m = result_mesh;
      if (!extrinsic) m.V = (1 - t) * start + t * r.mesh.V;
      else if (t <= 0.5) m.V = (1 - 2 * t) * start + 2 * t * r.mesh.V;
      else m.V = (2 - 2 * t) * r.mesh.V + (2 * t - 1) * er.mesh.V;
      write_mesh(step_path(k), m);
    }
    if (!skeleton_out.empty()) {
      std::string obj = skeleton_out;
      const auto dot = obj.rfind('.');
      obj = (dot == std::string::npos ? obj : obj.substr(0, dot)) + ".obj";
      write_skeleton(obj, skeleton_out, r.skeleton.skeleton);
    }
    const double write_seconds = clock.seconds();
    if (!report_path.empty()) {
      write_symmetrize_report(report_path, r, skeleton, opt, report_info(write_seconds), extrinsic ? &er : nullptr);
    }
    if (!quiet) {
      print_warnings(r.warnings, wr);
      std::printf(
          "%s: %zu pairs, %zu chains, %d vertices | map involution violation %.1f%%, far partners "
          "%.1f%% | "
          "seconds: skeleton %.2f%s, backbone %.2f, symmetrize %.2f\n",
          output.c_str(), r.pairs.size(), r.correspondence.chains.size(), r.mesh.num_vertices(),
          100.0 * r.involution_violation, 100.0 * r.implausible_partners, skeleton_seconds,
          proxy_skeleton ? " (proxy)" : "", backbone_seconds, r.seconds.total);
      if (!r.unused.removed.empty())
        std::printf("%s: %zu unused segment%s removed with %s surface, %d -> %d vertices (the report maps "
                    "them; --keep-unused keeps them)\n",
                    output.c_str(), r.unused.removed.size(), r.unused.removed.size() == 1 ? "" : "s",
                    r.unused.removed.size() == 1 ? "its" : "their", mesh.num_vertices(), r.mesh.num_vertices());
      if (extrinsic)
        std::printf("%s: extrinsic, mirror error %.2f%% -> %.2f%% of the diagonal in %d rounds (%.2f s)\n",
                    output.c_str(), 100.0 * er.mirror_error_before, 100.0 * er.mirror_error_after, er.rounds, er.seconds);
    }
    return 0;
  });
}
