// Benchmark of backbone detection with the skeleton given, at the end-node counts of SIS
// Table 1 (5, 8, 18, 32): genetic and exhaustive search side by side, medians of several runs;
// `auto` with the default thread count (all hardware threads) and with one.
//
//   skelsym-bench-backbone [--runs N]
//
// Skeletons: stick figures built here (a spine with limb pairs, each limb 20-30% longer on the
// right and bent at random), so that the end-node count is exact.
#include <algorithm>
#include <limits>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "skelsym/backbone/backbone.h"
#include "skelsym/core/stopwatch.h"
#include "skelsym/skeleton/key_graph.h"

namespace {

using namespace skelsym;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
}

// Appends a chain of `count` nodes; radii go linearly from r0 to r1 (the skeleton stage always
// gives radii and end-node SDF, so that the timed affinities include the taper and SDF terms).
int add_chain(std::vector<double>& R, std::vector<Vec3>& P, std::vector<std::array<int, 2>>& E, int from,
              Vec3 dir, double step, int count, std::mt19937& rng, double r0, double r1) {
  int prev = from;
  Vec3 p = P[static_cast<std::size_t>(from)];
  for (int k = 0; k < count; ++k) {
    dir += 0.05 * Vec3(static_cast<double>(rng() % 200) / 100.0 - 1.0, static_cast<double>(rng() % 200) / 100.0 - 1.0, 0.0);
    p += step * dir.normalized();
    P.push_back(p);
    R.push_back(r0 + (r1 - r0) * (count > 1 ? static_cast<double>(k) / (count - 1) : 1.0));
    const int id = static_cast<int>(P.size()) - 1;
    E.push_back({prev, id});
    prev = id;
  }
  return prev;
}

// A spine with `pairs` limb pairs, a head and a tail, limbs forked `forks` times at the tip
// (each fork adds end nodes on both sides), plus one unpaired limb if `extra`:
// 2·pairs·(1 + forks) + 2 (+1) end nodes.
SkeletonGraph stick_figure(int pairs, int forks, bool extra, std::uint32_t seed) {
  std::mt19937 rng(seed);
  SkeletonGraph g;
  std::vector<Vec3> P{Vec3(0.5, 0.05, 0.5)};
  std::vector<double> R{0.06};
  std::vector<std::array<int, 2>> E;
  const double spine_step = 0.9 / (10.0 * (pairs + 1));
  int spine = add_chain(R, P, E, 0, Vec3(0, 1, 0), spine_step, 5, rng, 0.06, 0.08);  // tail end
  if (extra) add_chain(R, P, E, spine, Vec3(0.2, -0.5, 1), 0.01, 8, rng, 0.03, 0.02);  // an unpaired limb
  for (int k = 0; k < pairs; ++k) {
    const double asym = 1.2 + 0.1 * static_cast<double>(rng() % 100) / 100.0;
    for (const int side : {-1, 1}) {
      const double step = side < 0 ? 0.012 : 0.012 * asym;
      const int tip = add_chain(R, P, E, spine, Vec3(side, 0.1, 0), step, 12, rng, 0.05, 0.03);
      for (int f = 0; f < forks; ++f)
        add_chain(R, P, E, tip - 4, Vec3(side, -0.6 - 0.3 * f, 0), step, 5, rng, 0.03, 0.02);
    }
    spine = add_chain(R, P, E, spine, Vec3(0, 1, 0), spine_step, 10, rng, 0.08, 0.08);
  }
  add_chain(R, P, E, spine, Vec3(0, 1, 0), 0.02, 5, rng, 0.06, 0.05);  // head
  g.positions.resize(static_cast<Eigen::Index>(P.size()), 3);
  for (std::size_t i = 0; i < P.size(); ++i) g.positions.row(static_cast<Eigen::Index>(i)) = P[i].transpose();
  for (auto e : E) g.edges.push_back({std::min(e[0], e[1]), std::max(e[0], e[1])});
  std::sort(g.edges.begin(), g.edges.end());
  g.radius = Eigen::Map<const Eigen::VectorXd>(R.data(), static_cast<Eigen::Index>(R.size()));
  // SDF at end nodes only, as the skeleton stage computes it: about the diameter there.
  std::vector<int> degree(P.size(), 0);
  for (const auto& e : g.edges) ++degree[static_cast<std::size_t>(e[0])], ++degree[static_cast<std::size_t>(e[1])];
  g.sdf = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(P.size()), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < P.size(); ++i)
    if (degree[i] == 1) g.sdf(static_cast<Eigen::Index>(i)) = 2.0 * R[i];
  g.normalization.scale = 1.0;
  return g;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--runs" && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
  struct Size {
    int pairs, forks;
    bool extra;
  };
  std::printf("| end nodes | key nodes | C(K,2) | auto: search | auto: seconds | auto, 1 thread: seconds | genetic: evaluations | genetic: seconds | exhaustive: seconds | GA = exhaustive optimum (of 10 seeds) | weak, tie-broken | star junctions |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Size sz : {Size{1, 0, true}, Size{3, 0, false}, Size{4, 1, false}, Size{5, 2, false}}) {
    const SkeletonGraph g = stick_figure(sz.pairs, sz.forks, sz.extra, 7);
    const KeyGraph kg = key_graph(g);
    const int K = kg.num_key_nodes();
    BackboneOptions a = BackboneOptions::recommended();
    BackboneOptions a1 = a;
    a1.threads = 1;
    BackboneOptions ga = a;
    ga.search = SearchMode::Genetic;
    BackboneOptions ex = a;
    ex.search = SearchMode::Exhaustive;
    std::vector<double> ta, t1, tg, te;
    BackboneResult ra, r1, rg, re;
    for (int r = 0; r < runs; ++r) {
      ra = detect_backbone(g, a);
      ta.push_back(ra.seconds.total);
      r1 = detect_backbone(g, a1);
      t1.push_back(r1.seconds.total);
      rg = detect_backbone(g, ga);
      tg.push_back(rg.seconds.total);
      re = detect_backbone(g, ex);
      te.push_back(re.seconds.total);
    }
    int optimal = 0, tie_broken = 0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      BackboneOptions s = ga;
      s.genetic.seed = seed;
      // The search's optimum: the first ranking's best (a weak detection's tie-break may report
      // another candidate, the same one for both searches when they rank alike).
      if (detect_backbone(g, s).top.front().score >= re.top.front().score - 1e-12) ++optimal;
      tie_broken += re.tie_broken ? 1 : 0;
    }
    if (r1.path != ra.path || r1.score != ra.score) {
      std::fprintf(stderr, "error: 1 thread and %d threads disagree\n", std::max(1, static_cast<int>(std::thread::hardware_concurrency())));
      return 1;
    }
    std::printf("| %zu | %d | %d | %s | %.4f | %.4f | %d | %.4f | %.4f | %d / 10 | %s | %d |\n", kg.end_nodes.size(), K,
                K * (K - 1) / 2, ra.search.c_str(), median(ta), median(t1), rg.candidates_evaluated, median(tg), median(te), optimal,
                tie_broken > 0 ? "yes" : "no", ra.star_junctions);
    std::fflush(stdout);
  }
  return 0;
}
