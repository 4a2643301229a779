#pragma once
/// \file
/// Skeleton symmetrization by graph edits (SIS §5.1, Fig. 5): the joining nodes of matched
/// branches move to their middle on the backbone, and each matched chain pair is stretched
/// uniformly to the average length. (The third edit, removing unused segments, acts on the
/// surface; see symmetrize.h.)

#include <array>
#include <string>
#include <vector>

#include "skelsym/skeleton/skeleton_graph.h"
#include "skelsym/symmetrize/skeleton_correspondence.h"

namespace skelsym {

/// Which edits to make.
struct SkeletonEditOptions {
  bool move_joins = true;        ///< edit (c): joining nodes of a pair to their middle on P
  bool equalize_lengths = true;  ///< edit (d): matched chains to their average length
  /// A chain that starts on the backbone is stretched only where it is outside the body:
  /// beyond its last node (walking in from the tip) whose skeleton radius exceeds
  /// body_radius_factor × the limb's own radius (the median radius of the chain's outer half).
  /// What a user sees as a limb's length is the part outside; where the joining node lies
  /// inside the body is an accident of the skeletonizer (measured: docs/symmetrize.md).
  bool stretch_outside_body = true;
  double body_radius_factor = 1.6;
  /// The two sides' body exits are trusted only if their outside lengths keep the ratio of
  /// the whole chains within this fraction; otherwise the whole chains are stretched. A thick
  /// thigh ends the walk half-way down one leg and not the other (TOSCA horse0: equal legs
  /// were made 0.27 and 0.52 of the diagonal long).
  double body_exit_tolerance = 0.3;
  /// Chains whose lengths differ by less than this fraction of their mean are left as they
  /// are: below it the difference is measurement noise (the skeleton's, and the surface
  /// estimate's under independent poses), and equal limbs must stay. Measured: 0.03 changed
  /// equal limbs of generated figures by up to 2.8%, 0.06 by at most 0.8%, with the 20%-longer
  /// limbs' result unchanged (docs/symmetrize.md); smaller real asymmetries are left alone.
  double length_tolerance = 0.06;
};

/// One edit, for the report.
struct SkeletonEdit {
  std::string kind;  ///< "move_join", "stretch"
  int pair = -1;     ///< index into SkeletonCorrespondence::pairs
  int chain = -1;    ///< index into SkeletonCorrespondence::chains ("stretch")
  /// move_join: arc positions of the two joins along P and the new common one (input units);
  /// stretch: the two chain lengths (the stretched part) and the mean of their new lengths
  /// (recorded only when a side is stretched).
  double before_a = 0, before_b = 0, after = 0;
};

/// The symmetrized skeleton: same nodes and edges, new positions.
struct SymmetrizedSkeleton {
  SkeletonGraph skeleton;
  std::vector<double> stretch_a, stretch_b;  ///< per chain, new length / old length
  /// Per chain, {side A, side B} index into the chain of the node the stretch starts at (0, or
  /// where the limb leaves the body; see `stretch_outside_body`).
  std::vector<std::array<int, 2>> stretch_start;
  std::vector<SkeletonEdit> edits;
};

/// Applies the edits. Nodes outside matched chains (unused segments) follow the node they hang
/// from; backbone nodes do not move. `g.radius` is used by `stretch_outside_body` (ignored when
/// empty).
/// \param stretch if given (one {side A, side B} factor per chain), these stretch factors are
///        used instead of the ones that equalize skeleton lengths (see `symmetrize`, which
///        corrects them by the limb lengths measured on the surface).
SymmetrizedSkeleton symmetrize_skeleton(const SkeletonGraph& g, const SkeletonCorrespondence& c,
                                        const SkeletonEditOptions& options = {},
                                        const std::vector<std::array<double, 2>>* stretch = nullptr);

}  // namespace skelsym
