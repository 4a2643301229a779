// Backbone detection on generated articulated figures with known left/right pairs: a figure is
// solved when every left/right pair is matched and nothing else is paired.
#include <catch2/catch.hpp>

#include <set>
#include <sstream>
#include <string>

#include "skelsym/backbone/backbone.h"
#include "skelsym/skeleton/extract_skeleton.h"
#include "support/figure_generator.h"
#include "support/figure_pairs.h"

using namespace skelsym;
using namespace skelsym::test;

namespace {

struct Outcome {
  bool solved = false;
  std::string why;
};

Outcome run(const FigureOptions& fo, const BackboneOptions& bo) {
  const Figure f = make_figure(fo);
  const SkeletonExtractionResult sk = extract_skeleton(f.mesh);
  const BackboneResult r = detect_backbone(sk.skeleton, bo);
  const std::set<std::pair<int, int>> found = found_pairs(f, r), expected = expected_pairs(f);
  Outcome o;
  o.solved = found == expected;
  if (!o.solved) {
    std::ostringstream s;
    s << "seed " << fo.seed << ": found";
    for (const auto& [a, b] : found) s << " (" << a << "," << b << ")";
    s << " expected";
    for (const auto& [a, b] : expected) s << " (" << a << "," << b << ")";
    o.why = s.str();
  }
  return o;
}

}  // namespace

TEST_CASE("generated figures with asymmetric, independently posed limbs are solved", "[backbone][generated][slow]") {
  // 24 humans and 24 quadrupeds: right limbs 20% longer, limbs posed independently up to 30°,
  // every second figure with left/right attachments staggered along the spine.
  int solved = 0, total = 0;
  for (std::uint32_t seed = 1; seed <= 24; ++seed)
    for (const bool quadruped : {false, true}) {
      FigureOptions fo = quadruped ? quadruped_preset(seed) : human_preset(seed);
      if (seed % 2 == 0) fo.joint_stagger = 0.03;
      const Outcome o = run(fo, BackboneOptions::recommended());
      ++total;
      if (o.solved) ++solved;
      else WARN((quadruped ? "quadruped " : "human ") << o.why);
    }
  INFO(solved << " of " << total << " solved");
  // Issue #3: at least 95%. Measured 48 of 48 with the recommended options (45 of 48 before
  // the taper-profile term, docs/backbone.md).
  CHECK(solved >= 0.95 * total);
}
