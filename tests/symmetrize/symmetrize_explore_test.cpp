// Exploration (hidden): limb length and thickness ratios after symmetrization, per variant.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <set>

#include "skelsym/backbone/backbone.h"
#include "skelsym/skeleton/extract_skeleton.h"
#include "skelsym/symmetrize/symmetrize.h"
#include "support/figure_generator.h"
#include "support/figure_pairs.h"
#include "support/symmetry_eval.h"

using namespace skelsym;
using namespace skelsym::test;

TEST_CASE("explore symmetrize variants on generated figures", "[.explore]") {
  std::vector<SymmetrizeOptions> variants(4);
  variants[0].length_rounds = 0, variants[0].edits.stretch_outside_body = false;  // the paper
  variants[1].length_rounds = 0;                                                 // outside body
  variants[3].length_rounds = 0, variants[3].edits.stretch_outside_body = false, variants[3].laplacian.w_L = 1.0;
  std::vector<double> dev(variants.size(), 0.0), tdev = dev;
  int n = 0;
  for (std::uint32_t seed = 1; seed <= 6; ++seed)
    for (const bool quad : {false, true}) {
      FigureOptions fo = quad ? quadruped_preset(seed) : human_preset(seed);
      fo.thickness_asymmetry = 0.2;
      const Figure f = make_figure(fo);
      const SkeletonExtractionResult sk = extract_skeleton(f.mesh);
      const BackboneResult b = detect_backbone(sk.skeleton, BackboneOptions::recommended());
      const LimbSampling ls = sample_limbs(f);
      const auto m0 = measure_limbs(ls, f.mesh);
      auto find = [](const std::vector<LimbMeasure>& m, int id) {
        for (const auto& x : m) if (x.limb_id == id) return x;
        return LimbMeasure{};
      };
      const std::set<std::pair<int, int>> found = found_pairs(f, b);
      for (std::size_t v = 0; v < variants.size(); ++v) {
        const SymmetrizeResult r = symmetrize(f.mesh, b.skeleton, b.path, b.pairs, variants[v]);
        const auto m1 = measure_limbs(ls, r.mesh);
        std::printf("seed %u %s v%zu:", seed, quad ? "quad" : "human", v);
        for (const auto& p : f.pairs) {
          if (!found.count({std::min(p[0], p[1]), std::max(p[0], p[1])})) { std::printf(" (pair %d unsolved)", p[0]); continue; }
          const double lr = find(m1, p[1]).length / find(m1, p[0]).length, tr = find(m1, p[1]).thickness / find(m1, p[0]).thickness;
          std::printf(" L %.3f T %.3f", lr, tr);
          dev[v] += std::abs(lr - 1), tdev[v] += std::abs(tr - 1);
          if (v == 0) ++n;
        }
        std::printf("\n");
      }
    }
  for (std::size_t v = 0; v < variants.size(); ++v)
    std::printf("variant %zu: mean |L-1| %.4f, mean |T-1| %.4f over %d pairs\n", v, dev[v] / n, tdev[v] / n, n);
}
