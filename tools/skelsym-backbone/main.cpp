// skelsym-backbone: the backbone of a shape's skeleton and the reflective end-node matching.
#include <cstdio>
#include <string>

#include "skelsym/backbone/backbone.h"
#include "skelsym/backbone/backbone_report.h"
#include "skelsym/core/stopwatch.h"
#include "skelsym/core/version.h"
#include "skelsym/io/atomic_file.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/io/skeleton_io.h"
#include "skelsym/skeleton/extract_skeleton.h"
#include "tool_common.h"

int main(int argc, char** argv) {
  using namespace skelsym;
  CLI::App app{
      "Finds the backbone of a shape: the skeleton path about which a reflective self-matching of "
      "the skeleton's end nodes is best (SIS §4), and that matching. Extracts the skeleton itself "
      "unless --skeleton gives one. Writes a JSON report (-o), in the input's coordinates.",
      "skelsym-backbone"};
  tool::add_version_flag(app);
  std::string mesh_path, skeleton_path, report_path, obj_path, search = "auto", solver = "auto";
  bool quiet = false, paper = false;
  BackboneOptions opt = BackboneOptions::recommended();
  SkeletonExtractionOptions sk;
  app.add_option("mesh", mesh_path, "input mesh (also used for the SDF when the skeleton has none)")->required();
  app.add_option("--skeleton", skeleton_path, "skeleton JSON from skelsym-skeleton (default: extract it)");
  app.add_option("-o,--output", report_path, "backbone report (.json)")->required();
  app.add_option("--obj", obj_path, "skeleton with backbone and pair links as OBJ groups");
  app.add_option("--top", opt.top, "candidates listed in the report")->capture_default_str();
  app.add_option("--seed", opt.genetic.seed, "seed of the genetic search")->capture_default_str();
  app.add_option("--search", search, "auto | genetic | exhaustive")->capture_default_str()
      ->check(CLI::IsMember({"auto", "genetic", "exhaustive"}));
  app.add_option("--solver", solver, "graph matching: auto | fgm | spectral-ipfp | exact")->capture_default_str()
      ->check(CLI::IsMember({"auto", "fgm", "spectral-ipfp", "ipfp", "exact"}));
  app.add_flag("--paper", paper,
               "the paper's reading: σ_b 0.04, no stem relaxation, no taper term, no relative SDF cut-off, no "
               "mirror order at star junctions, no tie-break of weak detections (unless given)");
  app.add_flag("-q,--quiet", quiet, "print errors only");
  auto* af = app.add_option_group("Affinity", "node and edge affinities (SIS §4.1), unit-cube units");
  CLI::Option* sigma_b_flag = af->add_option("--sigma-b", opt.affinity.sigma_b, "σ_b joining-position tolerance (paper 0.04)")->capture_default_str();
  af->add_option("--sigma-l", opt.affinity.sigma_l, "σ_l branch-length tolerance")->capture_default_str();
  af->add_option("--sigma-s", opt.affinity.sigma_s, "σ_s SDF tolerance; 0 = γ")->capture_default_str();
  CLI::Option* sigma_r_flag = af->add_option("--sigma-r", opt.affinity.sigma_r,
                 "σ_r branch taper-profile tolerance (not in the paper; 0 = off)")->capture_default_str();
  CLI::Option* sdf_rel_flag = af->add_option("--max-sdf-difference", opt.affinity.max_sdf_relative_difference,
                 "end nodes whose SDF differ by this relative amount or more cannot match (not in the paper; 0 = off)")
      ->capture_default_str();
  af->add_option("--sigma-d", opt.affinity.sigma_d, "σ_d path-length tolerance")->capture_default_str();
  CLI::Option* star_flag = af->add_option("--star-branches", opt.affinity.star_min_branches,
                 "at planar junctions with at least this many branches, pairs must mirror the branches' order "
                 "around the joint (not in the paper; 0 = off)")->capture_default_str();
  af->add_option("--star-tie-degrees", opt.affinity.star_tie_degrees,
                 "branches of a star closer than this in angle have no reliable order")->capture_default_str();
  CLI::Option* tie_flag = af->add_option("--tie-break-sigma-o", opt.tie_break_sigma_o,
                 "weak detections: re-rank the candidates within the weak margin by their roots' mirror "
                 "consistency with this tolerance (not in the paper; 0 = off)")->capture_default_str();
  af->add_option("--sigma-p", opt.score.sigma_p, "σ_p unused-segment penalty")->capture_default_str();
  af->add_option("--self-affinity", opt.affinity.self_affinity, "K_p of an unpaired end node")->capture_default_str();
  af->add_option("--knn", opt.affinity.knn, "k of the end-node kNN graph")->capture_default_str();
  CLI::Option* contract_flag = af->add_option("--contract", opt.contract_inner_branches,
                 "contract junction-to-junction branches shorter than this (0 = off)")->capture_default_str();
  auto* ga = app.add_option_group("Genetic search", "SIS §4.2");
  ga->add_option("--population", opt.genetic.population, "s")->capture_default_str();
  ga->add_option("--generations", opt.genetic.generations, "g")->capture_default_str();
  auto* sg = app.add_option_group("Skeleton", "when the skeleton is extracted here (see skelsym-skeleton)");
  sg->add_flag("--largest-component", sk.repair.keep_largest_component, "keep the largest component");
  sg->add_option("--prune-length", sk.prune.min_branch_length, "prune end branches shorter than this")
      ->capture_default_str();
  tool::add_fork_options(*sg, sk.forks);

  return tool::run(app, argc, argv, [&] {
    ensure_not_same_file(report_path, mesh_path);
    if (!skeleton_path.empty()) ensure_not_same_file(report_path, skeleton_path);
    if (!obj_path.empty()) ensure_not_same_file(obj_path, mesh_path);
    if (paper) {
      const BackboneOptions p = BackboneOptions::paper();
      if (sigma_b_flag->count() == 0) opt.affinity.sigma_b = p.affinity.sigma_b;
      if (contract_flag->count() == 0) opt.contract_inner_branches = p.contract_inner_branches;
      opt.affinity.max_stem = p.affinity.max_stem;
      if (sigma_r_flag->count() == 0) opt.affinity.sigma_r = p.affinity.sigma_r;
      if (sdf_rel_flag->count() == 0) opt.affinity.max_sdf_relative_difference = p.affinity.max_sdf_relative_difference;
      if (tie_flag->count() == 0) opt.tie_break_sigma_o = p.tie_break_sigma_o;
      if (star_flag->count() == 0) opt.affinity.star_min_branches = p.affinity.star_min_branches;
    }
    opt.search = search == "genetic" ? SearchMode::Genetic
                 : search == "exhaustive" ? SearchMode::Exhaustive : SearchMode::Auto;
    opt.solver = matcher_kind_from_string(solver);
    sk.progress = tool::stderr_progress(app.get_name(), quiet);

    Stopwatch clock;
    SkeletonGraph skeleton;
    double skeleton_seconds = 0.0;
    if (skeleton_path.empty()) {
      const SurfaceMesh mesh = read_mesh(mesh_path);
      skeleton = extract_skeleton(mesh, sk, mesh_path).skeleton;
      skeleton_seconds = clock.seconds();
    } else {
      skeleton = read_skeleton(skeleton_path);
    }
    const BackboneResult r = detect_backbone(skeleton, opt);

    BackboneReportInfo info;
    info.mesh_path = mesh_path;
    info.skeleton_path = skeleton_path;
    info.generator = std::string("skelsym-backbone ") + version();
    info.seed = opt.genetic.seed;
    info.seconds = {{"skeleton", skeleton_seconds}};
    write_backbone_report(report_path, r, opt, info);
    if (!obj_path.empty()) write_backbone_obj(obj_path, r);
    if (!quiet) {
      for (const auto& w : r.warnings) std::fprintf(stderr, "skelsym-backbone: warning: %s\n", w.c_str());
      std::printf("%s: backbone of %zu nodes, %zu pairs, %zu self | score %.4f (J %.4f, penalty %.4f)%s | %d of %d "
                  "key-node paths (%s, %s) | seconds: skeleton %.2f, backbone %.3f\n",
                  mesh_path.c_str(), r.path.size(), r.pairs.size(), r.self_nodes.size(), r.score, r.J,
                  r.penalty, r.confident ? "" : r.tie_broken ? ", WEAK (tie-broken)" : ", WEAK", r.candidates_evaluated,
                  r.key_nodes * (r.key_nodes - 1) / 2, r.search.c_str(), r.solver.c_str(), skeleton_seconds,
                  r.seconds.total);
    }
    return 0;
  });
}
