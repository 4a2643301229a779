#pragma once
/// \file
/// Backbone-guided intrinsic symmetrization of a triangle mesh (SIS §5): skeleton
/// correspondence, skeleton edits, skinning with stretched and scaled bones (M_S), the
/// reflected shape M_R from per-bone reflections, closest-point vertex correspondence, and the
/// Laplacian deformation of M_S towards the average of the two (Eq. 4).

#include <array>
#include <string>
#include <vector>

#include "skelsym/backbone/backbone.h"
#include "skelsym/core/progress.h"
#include "skelsym/core/surface_mesh.h"
#include "skelsym/skeleton/bones.h"
#include "skelsym/skeleton/skeleton_graph.h"
#include "skelsym/symmetrize/laplacian.h"
#include "skelsym/symmetrize/map_refinement.h"
#include "skelsym/symmetrize/skeleton_correspondence.h"
#include "skelsym/symmetrize/skeleton_symmetrization.h"
#include "skelsym/symmetrize/skinning.h"
#include "skelsym/symmetrize/unused_segments.h"

namespace skelsym {

/// Every parameter of `symmetrize`. Defaults are the paper's where it gives one.
struct SymmetrizeOptions {
  CorrespondenceOptions correspondence;
  /// SIS §5.1's first edit: remove the unused segments that break the symmetry (a lateral
  /// branch with nothing at its mirror image, an extra branch on one limb of a pair) with
  /// their surface, before averaging (unused_segments.h). Off: they are kept and carried along
  /// by their parent bone, and the output has the input's vertices and faces.
  bool remove_unused = true;
  UnusedSegmentOptions unused;  ///< its `correspondence` is replaced by the one above
  SkeletonEditOptions edits;
  /// RDP tolerance for the bones, unit-cube units (the paper gives none; docs/symmetrize.md).
  double bone_tolerance = 0.02;
  SkinningOptions skinning;
  /// Scale each side bone across its axis so that partners get their average thickness
  /// (the per-bone s_j of SIS §5.2).
  bool equalize_thickness = true;
  /// Thickness profiles are compared in this many arc-length bins per chain.
  int thickness_bins = 10;
  /// Partner chains whose mean thickness differs by less than this fraction are left alone
  /// (measurement noise, as `edits.length_tolerance`).
  double thickness_tolerance = 0.03;
  /// Rounds of correcting the stretch of chains that leave the backbone by the limb length
  /// measured on the surface (0 = skeleton lengths only, the paper), and the bins of that
  /// measurement (docs/symmetrize.md).
  int length_rounds = 4;
  int length_bins = 20;
  /// A surface measure further than this fraction from the skeleton's length of the same
  /// limb (from where it leaves the body) is taken as failed, and that pair keeps the skeleton
  /// lengths (docs/symmetrize.md).
  double limb_measure_tolerance = 0.5;
  /// The same for the ratio of the two sides' measures against the ratio of their skeleton
  /// lengths: the surface corrects the skeleton by a few %, not by a fifth (TOSCA david1's equal
  /// arms measured 0.20 and 0.25 of the diagonal, and one was shortened by a quarter).
  double limb_ratio_tolerance = 0.2;
  /// A surface measure that finds a pair unequal is used only if the skeleton's lengths put
  /// the longer limb on the same side and differ by at least this fraction of the surface's
  /// relative difference (docs/symmetrize.md, "Equal limbs of real shapes stay equal").
  double length_confirm_fraction = 0.25;
  /// When the surface measure of a pair is not used (above), stretch by the skeleton lengths
  /// (the paper) instead of leaving the pair's lengths alone. Off: on TOSCA, whose limbs are
  /// equal, the skeleton lengths made michael0's, horse5's and centaur0's limbs 5–10% unequal.
  bool skeleton_length_fallback = false;
  /// Each round's correction of a side's stretch stays between 1 and 1 + this × the change
  /// its measures ask for (target / before − 1; docs/symmetrize.md).
  double length_correction_limit = 2.0;
  /// After the rounds, a pair whose two measures are still more than this fraction of their
  /// difference before apart is given back its lengths.
  double length_kept_difference = 0.5;
  /// Vertex correspondence M_S ↔ M_R: candidates among the K nearest reflected vertices,
  /// cost = distance / mean edge length + normal_weight · (1 − cos normal angle).
  int neighbours = 8;
  double normal_weight = 2.0;
  /// Greedy pairing rounds among the K nearest (the vertices one round leaves over are
  /// paired among themselves in the next); the averaging targets use this map, each vertex
  /// left over taking its nearest image.
  int pairing_rounds = 4;
  /// Further rounds for the reported `symmetric_map` only, with 2K, 4K, … neighbours and
  /// partners within `max_offset` both ways: where the two sides are sampled differently, a
  /// left-over vertex's nearest left-over images lie beyond the first K. Vertices not in
  /// mutual pairs with 0 / 4 extra rounds: KIDS 12.3% / 4.0%, CGAL man.off 11.4% / 5.6%; a
  /// fifth (up to 32K) pairs the dense hands of TOSCA michael1 refined to 100k vertices
  /// (docs/symmetrize.md). The output shape does not depend on them.
  int wide_pairing_rounds = 5;
  /// Then, for the reported map too, the vertices still left over are paired along
  /// augmenting paths: a left-over takes a plausible partner (among the 2K nearest images,
  /// within `max_offset` both ways) whose partner takes another, and so on, until another
  /// left-over is reached, moving at most this many pairs on each side, each by a vertex or
  /// two (0 = off). Where one side has more vertices than the other over a few tens of edges,
  /// the wide rounds cannot pair them: not in mutual pairs with 0 / 32, CGAL man.off 5.5% /
  /// 3.5%, horse.ply 5.5% / 3.9%, libigl armadillo 6.4% / 4.3%, ground-truth scores within
  /// 0.3 points (docs/symmetrize.md).
  int augmenting_path_pairs = 32;
  /// Rounds of pair swaps on the reported map, after the surplus pairing: two pairs {i, j} and
  /// {k, l} become {i, k} and {j, l} where that lowers their summed two-way cost (k among i's
  /// candidates of the first pairing round; 0 = off). The 13 isometric TOSCA shapes: mean
  /// 95.1 → 96.2% within 0.05 (docs/symmetrize.md, "The reported map: pair swaps and far pairs
  /// released"). The output shape does not depend on it.
  int pair_swap_rounds = 2;
  /// After the swaps, vertices whose reported partner lies more than `far_pair_edges` mean
  /// edge lengths from their mirror image take their best one-way candidate instead, the
  /// farthest first, while at most `far_pair_release` of the vertices (and never more than
  /// `max_involution_violation`) are then not in mutual pairs (0 = off). TOSCA: 96.2 → 96.9%
  /// (same section). The output shape does not depend on it.
  double far_pair_release = 0.03;
  double far_pair_edges = 2.0;
  /// Last, for the reported map too, while more than this fraction of the vertices is left
  /// without a mutual partner, left-overs are paired with each other, the cheapest pairs
  /// first, however far (not with `plausible_map`). Where one side has more vertices (a
  /// longer or thicker limb), no involution of plausible pairs exists, and this is what keeps
  /// the map an involution up to the fraction (issue #4 asks 5%). Only as many as needed: each
  /// such pair is wrong both ways where the one-way nearest image was right. Measured
  /// (docs/symmetrize.md, "Plausible pairs only"): generated figures with right limbs 20%
  /// longer and thicker, not mutual 3.7–5.9% → at most 5%; 0 (a full involution): 0%, but
  /// TOSCA-full cat1 94.8 → 92.9% within 0.05. A refined map (`refine_map`) further from an
  /// involution than this and than the unrefined map is not used. `--max-involution-violation`
  double max_involution_violation = 0.05;
  /// The reported map keeps plausible pairs only: a pair of the local rounds whose vertices
  /// lie farther apart than `max_offset` after reflection is undone before the wide rounds,
  /// and a vertex left without a plausible partner keeps its nearest mirror image, one way.
  /// Off (the default), such pairs stand, which keeps the map an involution where the two
  /// sides are sampled differently (a longer or thicker limb has more vertices), but pairs
  /// vertices far from their image: 6% of TOSCA david1's, up to 18% on real meshes; on
  /// victoria1 a block of a foot's vertices was paired with itself. Measured
  /// (docs/symmetrize.md, "Plausible pairs only"): TOSCA 5k within 0.05, mean 93.6 → 94.4%;
  /// vertices not in mutual pairs up to 3.6% there, but 6.1% on a generated figure with
  /// 20% longer right limbs and 5–13% on 8 of 20 CGAL, libigl and other animals. The output shape
  /// does not depend on it. `--plausible-map`
  bool plausible_map = false;
  /// A correspondence whose two vertices lie farther apart than this (unit-cube units) after
  /// reflection is not used as a constraint (our stand-in for the paper's spectral
  /// geodesic-consistency pruning; docs/symmetrize.md).
  double max_offset = 0.05;
  /// Average a vertex and its partner's image about the vertex's heaviest bone: the target's
  /// distance from the bone is the mean of the two distances (its direction the Cartesian
  /// mean's). The plain mean (false, the paper) pulls a tube inwards wherever the two sides'
  /// correspondence is turned about the limb axis (independently posed limbs twist their
  /// frames), thinning limbs that were already equal (docs/symmetrize.md).
  bool radial_average = true;
  /// With `radial_average`: the target keeps the vertex's own direction from its bone and
  /// its place along it, and only its distance from the bone is averaged with the partner's
  /// (false: the direction and place of the Cartesian mean). The partner's angular mismatch
  /// about the bone then no longer pulls the surface inwards (docs/symmetrize.md).
  bool radial_only = true;
  /// Refine the torso's (centre bones') mirror planes on the surface: iterative-closest-point
  /// rounds per arc-length bin of the backbone (0 = planes from the limb directions only, as
  /// before; docs/symmetrize.md).
  int centre_plane_rounds = 15;
  int centre_plane_bins = 6;
  double centre_plane_max_turn_deg = 20.0;
  /// A bin's plane is fitted to at most this many of its vertices, evenly spaced (0 = all);
  /// every centre vertex stays a possible partner. A plane needs about a thousand points:
  /// against all, the scores moved by ≤ 0.2 points, and against 2000 by ≤ 0.2 points while the
  /// reflection stage took 5–13% less (docs/symmetrize.md).
  int centre_plane_max_vertices = 1000;
  /// Second start of the refinement from the limb roots' surface (inner quarter of the chains;
  /// 0 = off): a posed quadruped's limbs tilt the skeleton estimate by 14–22°.
  double centre_plane_root_fraction = 0.25;
  /// Then each bin's fit starts once more from its plane turned about the backbone's axis by
  /// ±k · `centre_plane_spin_deg` (k = 1..steps; the turned plane that fits best as it
  /// stands), and keeps the result when it fits better (0 steps = off): the rounds settle in
  /// the nearest minimum, and TOSCA victoria1's pelvis, turned against her chest, is not
  /// reached from the limbs' planes. Measured (docs/symmetrize.md, "Torso planes turned about
  /// the backbone"): TOSCA 5k mean 94.70 → 94.98%, victoria1 84.9 → 88.7%, with
  /// `refine_map` 96.80 → 96.91% and all 13 at ≥ 90% (victoria1 87.5 → 90.7%).
  int centre_plane_spin_steps = 2;
  double centre_plane_spin_deg = 15.0;
  /// The planes of the backbone's ends beyond the outermost limb joins (a head, a tail),
  /// turned about the end's axis to fit its own surface (`SkeletonMirror::refine_end_planes`):
  /// planes searched (0 = none), the gain over the current ones needed to change them, and
  /// how close to the best fit a plane less turned from the torso's may be and still win.
  int end_plane_steps = 36;
  double end_plane_min_gain = 0.05;
  double end_plane_near_best = 0.1;
  /// A vertex skinned to a centre bone beyond the outermost limb joins (P running into a tail
  /// or a neck) is also reflected across the body's plane at the nearest join, and takes the
  /// image nearer the surface (false: the bone's own plane, which turns with a tail bent
  /// sideways and sends the rump around its root astray; docs/symmetrize.md).
  bool body_plane_beyond_joins = true;
  /// An unused branch hanging off the backbone (no pair claims it) gets the mirror plane where
  /// it joins (`SkeletonMirror::adopt_unused_branches`); before, it had none and its vertices
  /// were paired with themselves. When its vertices, reflected across that plane, land within
  /// this × their mean distance from the branch of its own surface, it lies on the plane (a
  /// snout or a second end of the head that the backbone does not run through), and the
  /// torso's and ends' planes are fitted again with it. Otherwise it is mirrored only, and only
  /// if the reflection lands on the surface (an unmatched partner is there). 0 = neither.
  /// Measured (2026-12-24): snouts and heads of TOSCA wolf0, wolf1, horse0, tosca_full cat1,
  /// CGAL elk, hsis cow and libigl horse_quad 0.07–0.23; branches off to one side 0.37
  /// (tosca_full michael1's chest) to 1.9 (CGAL elephant). TOSCA-full cat1 83.1 → 94.8% within
  /// 0.05, michael1 81.3 → 83.8% (docs/symmetrize.md, "Branches off the backbone").
  double central_branch_ratio = 0.3;
  /// A vertex skinned to a limb chain within this fraction of the chain's arc length from
  /// the backbone (shoulders, hips) is also reflected across the torso's plane where the limb
  /// joins, and takes that image when it lands nearer the surface than the limb's, on a
  /// vertex of a centre bone or of the partner chain (0 = only through the limb's frames;
  /// docs/symmetrize.md).
  double body_plane_limb_root = 0.2;
  /// The root region [0, `body_plane_limb_root`) of each chain split into this many bands of
  /// chain ratio; per chain and band, all root vertices take the torso plane's image or all
  /// the limb's, whichever lands nearer the surface on average (0 = chosen per vertex;
  /// docs/symmetrize.md).
  int body_plane_limb_root_bands = 4;
  /// Per matched chain, search the twist of one side's frames about the chain's axis among
  /// this many angles, kept where it brings side A's mirrored vertices closer to side B's
  /// surface by more than `chain_twist_min_gain` (trimmed mean distance; 0 or 1 = off;
  /// docs/symmetrize.md).
  int chain_twist_steps = 36;
  double chain_twist_min_gain = 0.2;
  /// Then, per matched chain, search the shift of the image's place along the chain among
  /// 2 · this + 1 values in [−chain_shift_max, chain_shift_max] (fractions of the chain; the
  /// tips stay matched), kept where side A's mirrored vertices land closest to side B's
  /// surface (0 = off). On TOSCA (ground-truth mirror pairs within 0.05): michael0 91.8 →
  /// 95.5%, victoria1 80.3 → 83.2%, david1 69.6 → 75.0% (docs/symmetrize.md).
  int chain_shift_steps = 12;
  double chain_shift_max = 0.15;
  /// Then the outer part of each matched chain (chain ratio ≥ `chain_end_ratio`: a hand, a
  /// foot, which the chain's one twist does not turn with a wrist's own turn) gets a rigid
  /// motion of side A's images onto side B's surface, by trimmed iterative closest point
  /// (`chain_end_rounds` at most; 0 = off), kept where it lowers their mean distance to the
  /// surface by more than `chain_end_min_gain` (SkeletonMirror::refine_chain_ends;
  /// docs/symmetrize.md).
  double chain_end_ratio = 0.8;
  int chain_end_rounds = 20;
  double chain_end_min_gain = 0.1;
  /// The end's motion is fitted to side A's vertices below this chain ratio only, in
  /// (`chain_end_ratio`, 1] (1 = the whole outer part): the digits beyond it (fingers, toes),
  /// which articulate on their own, move with the hand or foot but do not decide its motion.
  /// Where fewer than 50 of the end's samples lie below it, the whole end is fitted.
  /// TOSCA-full michael1 (its hands 28% of the ground-truth pairs): 88.5 → 91.9% within 0.05
  /// (docs/symmetrize.md, "Hands and feet get a rigid refinement").
  double chain_end_fit_ratio = 0.9;
  /// The end's ICP also starts from its images shifted by ± this many of their largest
  /// standard deviations along each of their principal axes (6 more starts; 0 = off); the best
  /// of those is kept where its trimmed distance is lower by more than `chain_end_min_gain`.
  /// TOSCA horse5 94.8 → 97.3%, the gorilla 68.2 → 76.6% (docs/symmetrize.md).
  double chain_end_start_shift = 0.5;
  LaplacianOptions laplacian;  ///< w_L = 0.6
  /// Rounds of local smoothing where faces came out flipped (0 = leave them).
  int untangle_rounds = 10;
  /// Skip the Laplacian averaging (output = M_S, the skinned shape).
  bool skeleton_only = false;
  /// Refine the reported `symmetric_map` by geodesic consistency on the input surface
  /// (map_refinement.h). Off by default for its cost: 2 × 96 shortest-path searches over the
  /// mesh (TOSCA 5k: +0.2 to +6.4 points within 0.05, 12 of 13 shapes at ≥ 90%, 2026-12-24;
  /// CGAL camel 0.21 s beside the rest's 0.12 s; docs/symmetrize.md). The output shape does
  /// not depend on it. `--refine-map`
  bool refine_map = false;
  MapRefinementOptions map_refinement;  ///< its `threads` is replaced by `threads`
  /// Above this many vertices `refine_map` is skipped with a warning: on michael1 refined to
  /// 100k vertices it took 8.7 s and 0.8 GB and then left more than 5% of the vertices
  /// unpaired, so its map could not be used; up to KIDS's 60k it was (docs/symmetrize.md).
  int refine_map_max_vertices = 65000;
  /// Threads for the independent parts (the tip regions' SDF, the torso bins' planes, the
  /// chains' twists, the vertex correspondence); 0 = all hardware threads. Every part writes
  /// per-item results, so the output is the same, byte for byte, for any count (tested).
  int threads = 0;
  ProgressCallback progress;  ///< stages "correspondence", "skinning", "reflection", "deformation"
};

/// Per matched pair, before and after.
struct PairMeasure {
  int a_node = -1, b_node = -1;
  double length_a_before = 0, length_b_before = 0;  ///< skeleton branch length, join to tip
  double length_a_after = 0, length_b_after = 0;
  double sdf_a_before = 0, sdf_b_before = 0;  ///< mean SDF of the tip region (NaN if unknown)
  double sdf_a_after = 0, sdf_b_after = 0;
};

struct SymmetrizeTimings {
  double unused = 0, correspondence = 0, skinning = 0, reflection = 0, deformation = 0, measures = 0, total = 0;
  double map_refinement = 0;  ///< part of `measures` (0 unless `refine_map`)
};

/// The output and what was done.
struct SymmetrizeResult {
  /// Same vertices (count and order) and faces as the input, attributes kept, unless unused
  /// segments were removed (`unused.removed` not empty): then those of `unused.mesh`, and
  /// `unused.vertex_map_old_to_new` maps input to output vertex ids.
  SurfaceMesh mesh;
  /// The removal of unused segments: what was averaged (`unused.mesh`, `unused.skeleton`, on
  /// which the ids below refer) and the vertex maps. Empty when `remove_unused` was off.
  UnusedSegmentResult unused;
  /// Entry i: the output vertex mirroring vertex i.
  std::vector<int> symmetric_map;
  double involution_violation = 0;  ///< fraction of i with symmetric_map[symmetric_map[i]] ≠ i
  /// Fraction of the vertices whose reported partner is not a plausible mirror partner: the
  /// partner's image lies farther than `max_offset` from the vertex (`plausible_map`). The
  /// images are the reflection's, so with `refine_map` this also counts the refinement's
  /// deliberate departures from them.
  double implausible_partners = 0;
  /// Unused branches off the backbone mirrored as centre parts (`central_branch_ratio`), and
  /// those to one side mirrored only, onto an unmatched partner's surface.
  int central_branches = 0, mirrored_branches = 0;
  /// With `refine_map`: landmark pairs sampled and kept, and the vertices whose image changed.
  int map_landmarks_sampled = 0, map_landmarks_kept = 0, map_refined_vertices = 0;
  int constrained_vertices = 0;     ///< vertices with a kept correspondence constraint
  int untangled_faces = 0;          ///< faces flipped by the deformation, before untangling
  SkeletonCorrespondence correspondence;
  SymmetrizedSkeleton skeleton;     ///< the symmetrized skeleton
  BoneSet bones;
  std::vector<double> bone_thickness_scale;  ///< per bone s_j
  std::vector<PairMeasure> pairs;
  /// Per chain leaving the backbone, {side A, side B} visible limb length on the surface
  /// before and after (0 for other chains and where it could not be measured).
  std::vector<std::array<double, 2>> limb_lengths_before, limb_lengths_after;
  LaplacianStats laplacian;
  std::vector<std::string> warnings;
  SymmetrizeTimings seconds;
};

/// Symmetrizes `mesh` about `backbone` given the end-node pairs (as from `detect_backbone`).
/// \param skeleton the mesh's skeleton; `samples` (vertex ids of `mesh`) give the
///        skeleton-to-surface map; vertices no node lists are assigned to the nearest node
/// \throw InvalidInput for an empty mesh, non-finite coordinates, bad indices, a skeleton whose
///        samples are out of range, a backbone that is not a path, or no usable pair.
SymmetrizeResult symmetrize(const SurfaceMesh& mesh, const SkeletonGraph& skeleton, const std::vector<int>& backbone,
                            const std::vector<EndNodePair>& pairs, const SymmetrizeOptions& options = {});

/// Vertex normals (area-weighted face normals, normalized).
MatX3d vertex_normals(const MatX3d& V, const MatX3i& F);

}  // namespace skelsym
