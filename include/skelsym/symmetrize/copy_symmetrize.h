#pragma once
/// \file
/// Symmetrization by copying (SIS §3 "Intrinsic symmetrization", §6 Fig. 11/12): each matched
/// limb is replaced by the mirror image of its partner, limb by limb, and a lateral limb whose
/// partner is missing gets a synthesized mirror copy. The surface is rebuilt by cutting the
/// limb where it leaves the body, capping the cut, and taking the union (CGAL corefinement) of
/// the body with the mirrored, closed copy. Unlike average mode, vertex count and order change;
/// the result maps old to new vertex ids. Design, rules and measured limits:
/// docs/symmetrize.md ("Copy mode").

#include <string>
#include <vector>

#include "skelsym/backbone/backbone.h"
#include "skelsym/core/progress.h"
#include "skelsym/core/surface_mesh.h"
#include "skelsym/skeleton/skeleton_graph.h"
#include "skelsym/symmetrize/skeleton_correspondence.h"

namespace skelsym {

/// Which side of each matched limb pair is copied onto the other.
enum class CopySource {
  Left,   ///< the limb on the left side (see `CopyOptions`) is kept and copied
  Right,  ///< the limb on the right side
  /// Per limb pair: the more complete limb, i.e. the one with more end nodes in its sub-tree
  /// (fingers, claws), then the one with the larger surface area; left on a tie (areas within
  /// `auto_area_tolerance`).
  Auto,
};

/// Parameters of `copy_symmetrize`. Left and right: a side is on the +n side of the local
/// mirror plane, n oriented towards the positive direction of the world axis it is most
/// aligned with (so left = +x for a model whose mirror plane is x = 0, as the generated
/// figures). A curve and a plane have no handedness, so the backbone direction alone cannot
/// name a side: the world frame is the reference (docs/symmetrize.md).
struct CopyOptions {
  CopySource from = CopySource::Auto;
  /// Areas within this fraction of their mean count as equal in the `Auto` rule.
  double auto_area_tolerance = 0.01;
  CorrespondenceOptions correspondence;
  /// A limb leaves the body at the first node, walking in from its tip, whose skeleton radius
  /// exceeds this × the limb's own radius (the median radius over the outer half of the
  /// branch); the limb's surface is cut just outside it. As SkeletonEditOptions.
  double body_radius_factor = 1.6;
  /// The copy's open end is closed by a cone whose apex lies this many limb radii (at the
  /// cut) further into the body along the skeleton, so that the copy reaches into the body
  /// and the union hides the cone.
  double cap_depth_radii = 2.0;
  /// Synthesize a mirrored copy of an unpaired end-node branch that leaves the backbone's
  /// interior and is lateral (see `min_lateral_fraction`), when nothing lies at its mirror
  /// image. Off: such branches are left as they are.
  bool synthesize_missing = true;
  /// A branch is lateral when its tip lies farther from the local mirror plane than this
  /// fraction of its skeleton length (join to tip). A central part (a tail or a nose leaving
  /// the backbone's interior) lies near the plane and is not doubled.
  double min_lateral_fraction = 0.3;
  /// Its mirror image is free when no surface vertex lies within this many tip radii (the
  /// skeleton radius at the tip) of the mirrored tip.
  double free_tip_radii = 1.0;
  /// The backbone direction a pair's mirror plane must contain is taken over at least this
  /// many joining-node radii on either side of the pair's joins (one edge is junction noise).
  double tangent_window_radii = 1.0;
  /// Each copy's mirror plane (through the source's joining node) is shifted along its normal,
  /// by up to this many joining-node radii, to where the torso between the joins mirrors onto
  /// itself: skeleton junctions sit off the body's plane, towards their limbs. 0 = off.
  double torso_shift_radii = 0.5;
  double torso_trim = 0.8;  ///< fraction of the torso vertices kept (the nearest) in that fit
  /// A closed input that intersects itself (touching thighs, fingers: every TOSCA 5k mesh
  /// but the wolves, CGAL camel) cannot be united with a mirrored limb. With this on, it is
  /// first repaired where it intersects (CGAL's experimental remove_self_intersections: the
  /// faces there removed, the holes filled and smoothed), and the copies are made on the
  /// repaired surface; input vertices the repair removed or moved count as removed in the
  /// vertex maps. Off, or where the repair leaves intersections, a limb is copied only where
  /// the body without it does not intersect itself. On, a union that the corefinement's
  /// rounding made intersect itself along its seam is repaired the same way instead of the
  /// limb being skipped.
  bool repair_self_intersections = true;
  ProgressCallback progress;  ///< stage "copy", once per limb
};

/// One limb that was replaced or synthesized.
struct CopiedBranch {
  int pair = -1;            ///< index into SkeletonCorrespondence::pairs, −1 for a synthesized limb
  int source_end = -1;      ///< an end node of the copied limb (skeleton node id)
  int target_end = -1;      ///< the end node of the replaced limb, −1 for a synthesized limb
  int source_cut = -1;      ///< skeleton node where the source limb was cut off the body
  int target_cut = -1;      ///< where the replaced limb was cut (−1 when synthesized)
  bool source_left = true;  ///< the source is on the left side
  bool synthesized = false;
  int source_vertices = 0;  ///< input vertices of the copied surface
  int removed_vertices = 0; ///< input vertices of the replaced limb's surface
  double source_area = 0, target_area = 0;  ///< surface areas of the two limb regions (input units²)
  double source_length = 0, target_length = 0;  ///< skeleton length cut → tip (input units)
};

struct CopyTimings {
  double repair = 0;  ///< the self-intersection repair (CopyOptions::repair_self_intersections),
                      ///< also when it failed
  double correspondence = 0, regions = 0, surgery = 0, total = 0;
};

/// The output and what was done.
struct CopyResult {
  SurfaceMesh mesh;  ///< V and F only (attributes are dropped: the faces are new)
  /// #V_in: the output id of each input vertex, −1 where it was removed (a replaced limb,
  /// swallowed by a union, or removed or moved by the self-intersection repair). Kept vertices
  /// keep their exact position.
  std::vector<int> vertex_map_old_to_new;
  /// #V_out: the input vertex at each output vertex's position, −1 for new vertices.
  std::vector<int> vertex_map_new_to_old;
  /// #V_out: for a vertex of a copied limb, the input vertex it is the mirror image of; −1
  /// for the others (kept vertices, caps, intersection curves).
  std::vector<int> copy_of;
  /// #V_out: entry i is the output vertex mirroring i where that is known (a copied vertex
  /// and the surviving vertex it was copied from, both ways); i itself elsewhere.
  std::vector<int> symmetric_map;
  SkeletonCorrespondence correspondence;
  std::vector<CopiedBranch> copied;      ///< in the order they were applied
  std::vector<std::string> warnings;     ///< limbs skipped and why
  CopyTimings seconds;
};

/// \brief Symmetrizes `mesh` by copying limbs across `backbone` (as from `detect_backbone`).
///
/// Per matched limb pair (pairs sharing a limb are copied together) the source side is chosen
/// by `options.from`; the target limb's surface beyond where it leaves the body is removed and
/// the hole capped (CGAL triangulate, refine and fair), the source limb's surface is reflected
/// across the local mirror plane at its joining node (moved along the backbone to the
/// target's joining node), closed by a cone into the body, and united with the body (CGAL
/// corefinement). A limb whose step fails (self-intersecting copy, failed union) is left as
/// it was, with a warning. Deterministic.
/// \param skeleton the mesh's skeleton; `samples` (vertex ids of `mesh`) give which surface
///        belongs to which limb; vertices no node lists are assigned to the nearest node
/// \pre for a closed output, `mesh` is closed and manifold; a self-intersecting `mesh` is
///      repaired first (`options.repair_self_intersections`), and where that fails, a limb is
///      copied only where the body without it does not intersect itself
/// \throw InvalidInput for an empty mesh, non-finite coordinates, bad indices, a skeleton of
///        another mesh, a backbone that is not a path, or no usable pair (the mirror plane is
///        estimated from the pairs).
CopyResult copy_symmetrize(const SurfaceMesh& mesh, const SkeletonGraph& skeleton, const std::vector<int>& backbone,
                           const std::vector<EndNodePair>& pairs, const CopyOptions& options = {});

/// Parses "left", "right", "auto".
/// \throw InvalidInput for anything else.
CopySource parse_copy_source(const std::string& name);

}  // namespace skelsym
