#pragma once
/// \file
/// Extrinsic symmetrization (SIS §6, Figs. 1 and 9): after the intrinsic step, straighten the
/// pose so that the intrinsic reflection becomes a plane symmetry. The plane is fitted to the
/// symmetric vertex pairs; every bone turns half-way towards the mirror image of its partner's
/// pose (bones chained from the heaviest bone, so joints stay together); the surface follows by
/// linear blend skinning and is then deformed (Eq. 4) towards the mirrored average of each
/// vertex and its partner. Repeated, with the plane refitted, for a few rounds.

#include <vector>

#include "skelsym/core/surface_mesh.h"
#include "skelsym/core/types.h"
#include "skelsym/skeleton/bones.h"
#include "skelsym/skeleton/skeleton_graph.h"
#include "skelsym/symmetrize/laplacian.h"
#include "skelsym/symmetrize/skinning.h"

namespace skelsym {

/// A mirror plane {x : n·(x − point) = 0}, |n| = 1.
struct MirrorPlane {
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitX();
  [[nodiscard]] Vec3 reflect(const Vec3& x) const { return x - 2.0 * normal.dot(x - point) * normal; }
};

/// The plane that best maps vertex i onto vertex `symmetric_map[i]`: normal = the dominant
/// direction of the differences x_i − x_m(i), point = mean of the midpoints. Pairs that are not
/// mutual (m(m(i)) ≠ i) and self-matches are ignored.
/// \throw InvalidInput if the map has the wrong size, an index out of range, or no usable pair.
MirrorPlane fit_mirror_plane(const MatX3d& V, const std::vector<int>& symmetric_map);

/// Mean distance between a vertex and its partner's mirror image, |x_i − R(x_m(i))|, over the
/// mutual pairs, divided by the bounding-box diagonal (0 = extrinsically symmetric).
double mirror_error(const MatX3d& V, const std::vector<int>& symmetric_map, const MirrorPlane& plane);

/// Parameters of `extrinsic_symmetrize`.
struct ExtrinsicOptions {
  /// Rounds of plane fit, pose straightening and deformation (the plane moves as the pose
  /// straightens, so one round leaves the limbs short of the plane).
  int rounds = 3;
  /// Fraction of each bone's rotation towards its partner's mirror image applied per round
  /// (0.5 = both partners meet half-way).
  double turn = 0.5;
  /// A bone whose heaviest-bone vertices are fewer than this share of all vertices turns
  /// with its parent: a few vertices do not determine a rotation (a 36-vertex bone of a
  /// generated figure gave 103°, and its whole subtree followed).
  double min_bone_share = 0.01;
  /// Rounds of neighbour averaging of the displacement towards the mirrored average: the
  /// nearest-vertex map jitters by about an edge length, which would fold faces.
  int smoothing_rounds = 10;
  /// Rounds of local smoothing where faces came out turned over (0 = leave them).
  int untangle_rounds = 10;
  SkinningOptions skinning;
  /// w_L = 1: the two sides' details were averaged by the intrinsic step; only the pose
  /// changes here, so all detail is kept (the paper's 0.6 would shrink it once more per round).
  LaplacianOptions laplacian = {1.0};
};

/// The straightened shape.
struct ExtrinsicResult {
  SurfaceMesh mesh;  ///< same vertices (count and order) and faces; attributes kept
  MirrorPlane plane;  ///< fitted to the output
  double mirror_error_before = 0, mirror_error_after = 0;  ///< `mirror_error`, input and output
  int rounds = 0;
  int untangled_faces = 0;  ///< faces turned over by a round's deformation, before untangling
  double seconds = 0;
};

/// Straightens an intrinsically symmetric shape (the output of `symmetrize`) into a plane-
/// symmetric one.
/// \param mesh the shape; `symmetric_map` its intrinsic vertex map (entry i mirrors vertex i)
/// \param skeleton a skeleton of `mesh` (positions in `mesh`'s coordinates, samples = its
///        vertex ids), e.g. `SymmetrizeResult::skeleton.skeleton`
/// \param bones bones on that skeleton's node ids, e.g. `SymmetrizeResult::bones`
/// \throw InvalidInput for an empty mesh, a map of the wrong size or with bad indices, no
///        mutual pair, no bones, or options out of range (rounds < 1, turn outside (0, 1]).
ExtrinsicResult extrinsic_symmetrize(const SurfaceMesh& mesh, const std::vector<int>& symmetric_map,
                                     const SkeletonGraph& skeleton, const BoneSet& bones,
                                     const ExtrinsicOptions& options = {});

}  // namespace skelsym
