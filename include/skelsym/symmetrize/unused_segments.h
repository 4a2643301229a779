#pragma once
/// \file
/// The first of SIS §5.1's three skeleton edits: removing unused skeleton segments "and their
/// associated vertices on the shape" (Fig. 5 b), before averaging. A segment is unused when no
/// matched pair and not the backbone covers it; only the ones that break the symmetry are
/// removed: a lateral branch off the backbone with nothing at its mirror image (one ear, a
/// limb scanned on one side only), and extra branches on a limb whose partner has none (a claw
/// on one arm). Central unused parts (a nose, an udder, a tail leaving the backbone's interior)
/// are their own mirror image and stay. The surface beyond where such a branch leaves its body
/// or limb is cut off and the hole capped with a smooth patch. Rules and measured limits:
/// docs/symmetrize.md ("Unused segments").

#include <string>
#include <vector>

#include "skelsym/backbone/backbone.h"
#include "skelsym/core/surface_mesh.h"
#include "skelsym/skeleton/skeleton_graph.h"
#include "skelsym/symmetrize/skeleton_correspondence.h"

namespace skelsym {

/// Parameters of `remove_unused_segments`. Named as in copy mode (`CopyOptions`), whose limb
/// cut and planes this shares; the tests are stricter than copy mode's synthesis (two planes,
/// the root's distance too), because a removal loses surface.
struct UnusedSegmentOptions {
  CorrespondenceOptions correspondence;
  /// A branch leaves its body at the first node, walking in from its tip, whose skeleton
  /// radius exceeds this × the branch's own radius; its surface is cut just outside it.
  double body_radius_factor = 1.6;
  /// Lateral: the tip lies farther from the local mirror plane than this fraction of the
  /// limb's skeleton length (from where it leaves the body), or the limb leaves the body
  /// farther from the plane than `min_lateral_root` × the radius of its joining node. The
  /// plane is the nearest pair's, through the midpoint of where its two limbs leave the body.
  /// Central branches are not removed. Measured on generated figures with one limb removed
  /// (docs/symmetrize.md): the lone limbs leave the body 0.28–0.97 radii off the plane, heads
  /// and tails 0.01–0.18.
  double min_lateral_fraction = 0.3;
  double min_lateral_root = 0.25;
  /// Both tests again across the torso's mirror plane refined on the surface (as average mode
  /// refines it); a branch must pass both planes. Off: the pairs' plane alone.
  bool confirm_on_surface = true;
  /// The mirror image counts as occupied (the branch is kept, with a warning) when a surface
  /// vertex lies within this many tip radii of the mirrored tip.
  double free_tip_radii = 1.0;
  /// The backbone direction a mirror plane must contain, over this many joining-node radii.
  double tangent_window_radii = 1.0;
  /// Threads of the surface plane's refinement (0 = all hardware threads; no effect on the
  /// result). `symmetrize` passes its own.
  int threads = 0;
};

/// One branch whose surface was removed.
struct RemovedSegment {
  int end_node = -1;  ///< the branch's end node (input skeleton id)
  int cut_node = -1;  ///< first node outside the body or limb: it and all beyond are removed
  bool on_limb = false;  ///< an extra branch of a paired limb (else a lateral branch off the backbone)
  int removed_vertices = 0;  ///< input vertices of the removed surface
  double area = 0;           ///< area of the removed surface (input units²)
  double length = 0;         ///< skeleton length cut → tip (input units)
};

/// The trimmed shape and skeleton, and how they relate to the input.
struct UnusedSegmentResult {
  /// The input when nothing was removed (attributes kept); else V and F only, kept vertices
  /// first in input order, then the cap vertices.
  SurfaceMesh mesh;
  SkeletonGraph skeleton;          ///< removed nodes dropped; samples index `mesh`
  std::vector<int> backbone;       ///< renumbered into `skeleton`
  std::vector<EndNodePair> pairs;  ///< renumbered into `skeleton`
  std::vector<int> node_old_to_new;      ///< #N_in: new node id, −1 if removed
  std::vector<int> vertex_map_old_to_new;  ///< #V_in: output vertex, −1 if removed
  std::vector<int> vertex_map_new_to_old;  ///< #V_out: input vertex, −1 for cap vertices
  std::vector<RemovedSegment> removed;   ///< in the order they were cut
  std::vector<std::string> warnings;     ///< branches kept although unused, and why
  double seconds = 0;
};

/// \brief Removes the unused segments that break the symmetry about `backbone` (see the file
/// comment) with their surface, capping each cut (CGAL triangulate, refine and fair). A
/// branch whose cut would leave the surface open, self-intersecting or in more pieces is kept,
/// with a warning. Deterministic.
/// \param skeleton the mesh's skeleton (`samples` are vertex ids of `mesh`)
/// \throw InvalidInput for an empty mesh, non-finite coordinates, bad indices, a skeleton of
///        another mesh, a backbone that is not a path, or no usable pair.
UnusedSegmentResult remove_unused_segments(const SurfaceMesh& mesh, const SkeletonGraph& skeleton,
                                           const std::vector<int>& backbone, const std::vector<EndNodePair>& pairs,
                                           const UnusedSegmentOptions& options = {});

}  // namespace skelsym
