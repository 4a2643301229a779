// Benchmark of the skeleton stage: I/O, repair, skeletonization and SDF, side by side with
// calling CGAL's skeletonizer and SDF directly on the full mesh, in the same run.
//
//   skelsym-bench-skeleton [--runs N] [--baseline-runs N] [--no-baseline] [--no-subdivided]
//                          [--large-only] [--sdf-cgal] [mesh ...]
//
// --sdf-cgal: our stage's SDF cast with CGAL's AABB tree instead of the library's own caster.
//
// Without mesh arguments it runs the shared meshes listed below. Prints a Markdown table
// (medians over the runs) for docs/benchmarks.md, and per mesh whether the proxy skeleton has
// the same key-node graph as the full-mesh one.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/extract_mean_curvature_flow_skeleton.h>
#include <CGAL/mesh_segmentation.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "bench_common.h"
#include "skelsym/core/normalization.h"
#include "skelsym/core/stopwatch.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/mesh/mesh_check.h"
#include "skelsym/mesh/repair.h"
#include "skelsym/skeleton/extract_skeleton.h"
#include "skelsym/skeleton/key_graph.h"
#include "skelsym/skeleton/prune.h"

namespace {

using namespace skelsym;
using bench::median;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using CgalSkeleton = CGAL::Mean_curvature_flow_skeletonization<CgalMesh>::Skeleton;


CgalMesh to_cgal(const SurfaceMesh& m) {
  CgalMesh out;
  for (int i = 0; i < m.num_vertices(); ++i) out.add_vertex(Kernel::Point_3(m.V(i, 0), m.V(i, 1), m.V(i, 2)));
  for (int f = 0; f < m.num_faces(); ++f)
    out.add_face(CgalMesh::Vertex_index(m.F(f, 0)), CgalMesh::Vertex_index(m.F(f, 1)),
                 CgalMesh::Vertex_index(m.F(f, 2)));
  return out;
}

// CGAL used as its documentation shows: extract_mean_curvature_flow_skeleton, then
// sdf_values on every face. Returns the skeleton as a SkeletonGraph (pruned like ours, so the
// key-node graphs are comparable) and the two stage times.
struct Baseline {
  SkeletonGraph skeleton;
  double mcf_seconds = 0, sdf_seconds = 0;
};

Baseline run_cgal_directly(const SurfaceMesh& closed, const PruneOptions& prune) {
  Baseline b;
  CgalMesh cm = to_cgal(closed);
  Stopwatch clock;
  CgalSkeleton skel;
  CGAL::extract_mean_curvature_flow_skeleton(cm, skel);
  b.mcf_seconds = clock.seconds();
  clock.restart();
  auto sdf = cm.add_property_map<CgalMesh::Face_index, double>("f:sdf", 0.0).first;
  CGAL::sdf_values(cm, sdf);
  b.sdf_seconds = clock.seconds();

  SkeletonGraph& g = b.skeleton;
  const auto n = static_cast<int>(boost::num_vertices(skel));
  g.positions.resize(n, 3);
  g.samples.assign(static_cast<std::size_t>(n), {});
  for (int i = 0; i < n; ++i) {
    const auto& p = skel[static_cast<std::size_t>(i)].point;
    g.positions.row(i) << p.x(), p.y(), p.z();
    for (const auto v : skel[static_cast<std::size_t>(i)].vertices)
      g.samples[static_cast<std::size_t>(i)].push_back(static_cast<int>(v.idx()));
    std::sort(g.samples[static_cast<std::size_t>(i)].begin(), g.samples[static_cast<std::size_t>(i)].end());
  }
  for (const auto e : CGAL::make_range(boost::edges(skel))) {
    int a = static_cast<int>(boost::source(e, skel)), c = static_cast<int>(boost::target(e, skel));
    if (a == c) continue;
    if (a > c) std::swap(a, c);
    g.edges.push_back({a, c});
  }
  std::sort(g.edges.begin(), g.edges.end());
  g.edges.erase(std::unique(g.edges.begin(), g.edges.end()), g.edges.end());
  g.normalization = unit_cube_normalization(closed.V);
  prune_short_branches(g, prune);
  return b;
}

// Largest distance from an end node of `a` to its partner in `b` under the optimal
// one-to-one assignment (exhaustive for few end nodes, greedy beyond), or -1 when the counts
// differ.
double end_node_mismatch(const SkeletonGraph& a, const SkeletonGraph& b) {
  const auto ea = key_graph(a).end_nodes, eb = key_graph(b).end_nodes;
  if (ea.size() != eb.size()) return -1.0;
  const std::size_t n = ea.size();
  auto d = [&](std::size_t i, std::size_t j) {
    return (a.positions.row(ea[i]) - b.positions.row(eb[j])).norm();
  };
  std::vector<std::size_t> perm(n);
  for (std::size_t i = 0; i < n; ++i) perm[i] = i;
  double best = std::numeric_limits<double>::infinity();
  if (n <= 8) {
    do {
      double worst = 0.0;
      for (std::size_t i = 0; i < n; ++i) worst = std::max(worst, d(i, perm[i]));
      best = std::min(best, worst);
    } while (std::next_permutation(perm.begin(), perm.end()));
  } else {
    std::vector<char> used(n, 0);
    best = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      std::size_t arg = 0;
      double m = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < n; ++j)
        if (!used[j] && d(i, j) < m) m = d(i, j), arg = j;
      used[arg] = 1;
      best = std::max(best, m);
    }
  }
  return best;
}

struct Case {
  std::string name;
  SurfaceMesh mesh;
  double read_seconds = 0;
};

}  // namespace

int main(int argc, char** argv) {
  int runs = 3, baseline_runs = 3;
  bool baseline = true, subdivided = true, large_only = false, sdf_cgal = false;
  std::vector<std::string> paths;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
    else if (a == "--baseline-runs" && i + 1 < argc) baseline_runs = std::max(1, std::atoi(argv[++i]));
    else if (a == "--no-baseline") baseline = false;
    else if (a == "--no-subdivided") subdivided = false;
    else if (a == "--large-only") large_only = true;
    else if (a == "--sdf-cgal") sdf_cgal = true;
    else if (a == "--help") {
      std::puts("usage: skelsym-bench-skeleton [--runs N] [--baseline-runs N] [--no-baseline] [--no-subdivided] [--large-only] [--sdf-cgal] [mesh ...]");
      return 0;
    } else paths.push_back(a);
  }
  const std::string shared = SKELSYM_SHARED_DATA_DIR;
  if (paths.empty() && !large_only)
    for (const char* p : {"meshes/cgal/homer.off", "meshes/tosca_5k/david0.off", "meshes/cgal/camel.off",
                          "meshes/cgal/man.off", "meshes/cgal/armadillo.off", "meshes/common3d/horse.ply",
                          "meshes/tosca_full/michael1.off"})
      paths.push_back(shared + "/" + p);

  std::vector<Case> cases;
  for (const auto& p : paths) {
    Case c;
    c.name = p.substr(p.find_last_of('/') + 1);
    std::vector<double> t;
    for (int r = 0; r < runs; ++r) {
      Stopwatch clock;
      c.mesh = read_mesh(p);
      t.push_back(clock.seconds());
    }
    c.read_seconds = median(t);
    cases.push_back(std::move(c));
  }
  if (subdivided) {
    for (const char* p : {"meshes/cgal/armadillo.off", "meshes/cgal/man.off"}) {
      Case c;
      c.name = std::string(p).substr(std::string(p).find_last_of('/') + 1) + " ×4 (subdivided)";
      c.mesh = bench::subdivide(read_mesh(shared + "/" + p));
      cases.push_back(std::move(c));
    }
    // The same surfaces at exactly 100k vertices (longest-edge midpoint splits).
    for (const char* p : {"meshes/cgal/man.off", "meshes/cgal/homer.off", "meshes/cgal/armadillo.off"}) {
      Case c;
      c.name = std::string(p).substr(std::string(p).find_last_of('/') + 1) + " refined to 100k";
      c.mesh = bench::refine_to(read_mesh(shared + "/" + p), 100000);
      cases.push_back(std::move(c));
    }
  }

  std::printf("| mesh | V | F | read | repair | decimate | skeleton | sdf | **ours total** | CGAL MCF | CGAL SDF (all faces) | **CGAL total** | speed-up | end nodes ours / CGAL runs | max end-node offset to each CGAL run (%% diag) | CGAL run-to-run offsets (%% diag) | proxy 20k: total | proxy speed-up | proxy end nodes | proxy offset (%% diag) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases) {
    SkeletonExtractionOptions opt;
    opt.proxy_above_faces = 0;  // the full-mesh stage; the proxy has its own columns
    if (sdf_cgal) opt.sdf.ray_caster = SdfRayCaster::CgalAabb;
    std::vector<double> rep, dec, ske, sdf, tot;
    SkeletonExtractionResult r;
    for (int k = 0; k < runs; ++k) {
      r = extract_skeleton(c.mesh, opt, c.name);
      rep.push_back(r.seconds.repair);
      dec.push_back(r.seconds.decimate);
      ske.push_back(r.seconds.skeleton + r.seconds.prune);
      sdf.push_back(r.seconds.sdf);
      tot.push_back(r.seconds.total);
    }
    const int ours_ends = static_cast<int>(key_graph(r.skeleton).end_nodes.size());
    std::string base_cols = "– | – | – | – | – | – | – | – | – | – | –";
    // The same stage on a 20k-face proxy (the option for very large meshes).
    SkeletonExtractionResult rp;
    double proxy_total = 0.0;
    const bool try_proxy = c.mesh.num_faces() > 2 * opt.proxy.target_faces;
    if (try_proxy) {
      SkeletonExtractionOptions po = opt;
      po.proxy_above_faces = 1;
      std::vector<double> t;
      for (int k = 0; k < runs; ++k) {
        rp = extract_skeleton(c.mesh, po, c.name);
        t.push_back(rp.seconds.total);
      }
      proxy_total = median(t);
    }
    if (baseline) {
      SurfaceMesh closed = c.mesh;
      RepairOptions ro;
      repair_for_skeleton(closed, ro, c.name);
      std::vector<double> bm, bs;
      std::vector<Baseline> runs_of_cgal;
      for (int k = 0; k < baseline_runs; ++k) {
        // CGAL's collapse order follows heap addresses, so its result depends on the heap's
        // state: each run starts from a different one (a few thousand live blocks more), which
        // is what separate calls in a user's program see.
        std::vector<std::vector<char>> heap_state;
        for (int j = 0; j < 1000 * k; ++j) heap_state.emplace_back(static_cast<std::size_t>(16 + j % 64));
        runs_of_cgal.push_back(run_cgal_directly(closed, opt.prune));
        bm.push_back(runs_of_cgal.back().mcf_seconds);
        bs.push_back(runs_of_cgal.back().sdf_seconds);
      }
      const Baseline& b = runs_of_cgal.front();
      const double total = median(bm) + median(bs);
      // Offsets to every CGAL run, and between CGAL runs (its own run-to-run variation);
      // negative = end-node counts differ.
      std::vector<double> ours_to_cgal, cgal_to_cgal;
      for (const Baseline& x : runs_of_cgal) ours_to_cgal.push_back(end_node_mismatch(r.skeleton, x.skeleton));
      for (std::size_t i = 0; i < runs_of_cgal.size(); ++i)
        for (std::size_t j = i + 1; j < runs_of_cgal.size(); ++j)
          cgal_to_cgal.push_back(end_node_mismatch(runs_of_cgal[i].skeleton, runs_of_cgal[j].skeleton));
      const double diag = bounding_box_diagonal(c.mesh.V);
      auto offset_text = [&](double o) {
        char t[64];
        if (o < 0) std::snprintf(t, sizeof t, "counts differ");
        else std::snprintf(t, sizeof t, "%.2f", 100.0 * o / diag);
        return std::string(t);
      };
      // "a / b / c": one entry per CGAL run (or pair of runs), in run order.
      auto offsets_text = [&](const std::vector<double>& v) {
        std::string t;
        for (const double o : v) t += (t.empty() ? "" : " / ") + (o < 0 ? std::string("≠") : offset_text(o));
        return t.empty() ? std::string("–") : t;
      };
      std::string cgal_ends_text;
      for (const Baseline& x : runs_of_cgal)
        cgal_ends_text += (cgal_ends_text.empty() ? "" : ",") + std::to_string(key_graph(x.skeleton).end_nodes.size());
      const int cgal_ends = static_cast<int>(key_graph(b.skeleton).end_nodes.size());
      std::string proxy_cols = "– | – | – | –";
      if (try_proxy) {
        char pb[256];
        std::snprintf(pb, sizeof pb, "%.2f | %.1f× | %d / %d | %s", proxy_total, total / proxy_total,
                      static_cast<int>(key_graph(rp.skeleton).end_nodes.size()), cgal_ends,
                      offset_text(end_node_mismatch(rp.skeleton, b.skeleton)).c_str());
        proxy_cols = pb;
      }
      char buf[768];
      std::snprintf(buf, sizeof buf, "%.2f | %.2f | **%.2f** | %.1f× | %d / %s | %s | %s | %s", median(bm), median(bs),
                    total, total / median(tot), ours_ends, cgal_ends_text.c_str(), offsets_text(ours_to_cgal).c_str(),
                    offsets_text(cgal_to_cgal).c_str(), proxy_cols.c_str());
      base_cols = buf;
    }
    std::printf("| %s | %d | %d | %.3f | %.3f | %.3f | %.3f | %.3f | **%.2f** | %s |\n", c.name.c_str(),
                c.mesh.num_vertices(), c.mesh.num_faces(), c.read_seconds, median(rep), median(dec),
                median(ske), median(sdf), median(tot), base_cols.c_str());
    std::fflush(stdout);
  }
  return 0;
}
