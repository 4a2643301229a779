#pragma once
// Bone weights shared by the unused-segment test and the averaging that follows it. The test
// computes the input's bone weights when a lateral candidate needs the torso's plane (camel:
// 7 of its 21 ms); when it then removes nothing, average mode skins the same mesh with the
// same skeleton, bones and options, and takes them from here instead of computing them again.

#include <optional>
#include <vector>

#include "skelsym/symmetrize/skinning.h"
#include "skelsym/symmetrize/symmetrize.h"
#include "skelsym/symmetrize/unused_segments.h"

namespace skelsym::detail {

struct SkinningCache {
  SkinningOptions skinning;     ///< the options the weights are computed with
  double bone_tolerance = 0.0;  ///< RDP tolerance of the bones, in unit-cube lengths
  std::optional<BoneWeights> weights;  ///< of the input mesh and skeleton, once computed
};

/// `remove_unused_segments` with the bones and weights of `cache`'s options, leaving the
/// weights there when it computes them.
UnusedSegmentResult remove_unused_segments(const SurfaceMesh& mesh, const SkeletonGraph& skeleton,
                                           const std::vector<int>& backbone, const std::vector<EndNodePair>& pairs,
                                           const UnusedSegmentOptions& options, SkinningCache& cache);

}  // namespace skelsym::detail
