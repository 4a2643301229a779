#pragma once
/// \file
/// Synthetic articulated figures with ground truth, for tests and benchmarks: tapered tubes on
/// a stick skeleton (a spine plus limb polylines), left and right limbs posed independently and
/// of different lengths, meshed watertight by marching tetrahedra on an implicit smooth union.
/// What the ground truth means, presets and measured sizes: docs/figure_generator.md.

#include <array>
#include <cstdint>
#include <vector>

#include "skelsym/core/surface_mesh.h"
#include "skelsym/core/types.h"

namespace skelsym::test {

/// How the spine lies. `Auto`: upright (a human) for at most 2 pairs without a tail, else
/// horizontal (a quadruped, or an insect for 3–4 pairs).
enum class Posture { Auto, Upright, Horizontal };

/// What a limb is: one side of a left/right pair, or an unpaired limb on a spine end.
enum class LimbKind { Paired, Head, Tail };

/// Parameters of `make_figure`. Lengths are in figure units (a human is about 1.1 tall).
struct FigureOptions {
  std::uint32_t seed = 1;  ///< seeds the std::mt19937 that draws proportions and poses
  int limb_pairs = 2;      ///< 1..4 left/right pairs (upright: arms, legs, wings, mid pair)
  bool head = true;        ///< unpaired limb on the front/top spine end
  bool tail = false;       ///< unpaired limb on the back/bottom spine end
  Posture posture = Posture::Auto;
  /// Right limb length = left × (1 + this), per pair (e.g. 0.1..0.3).
  double length_asymmetry = 0.0;
  /// Right limb radii = left × (1 + this), per pair.
  double thickness_asymmetry = 0.0;
  /// Draw each pair's asymmetries uniformly from [0, the values above] instead.
  bool random_asymmetry = false;
  /// Every limb joint (and the root) is bent by an independent random angle up to this; head
  /// and tail by up to half of it. Left and right draw separately.
  double pose_angle_deg = 30.0;
  /// Left and right attachment points are shifted along the spine, independently, by up to
  /// this fraction of the spine length.
  double joint_stagger = 0.0;
  /// Ids of limbs to omit (see `Limb::id`). The other limbs stay exactly as they would be.
  std::vector<int> remove_limbs;
  /// Ids of limbs that get one extra small branch, a claw (SIS Fig. 11's composed claw): from
  /// the middle of the limb's last segment, perpendicular to it and away from the mirror
  /// plane, 0.6 × that segment long. It has no id and is not in `Figure::limbs`; its tip is in
  /// `Figure::claw_tips` and `end_points`. The rest of the figure stays exactly as it would be.
  std::vector<int> claw_limbs;
  /// Grid spacing of the mesher, as a fraction of the figure size (largest bounding-box
  /// extent). The default gives 10–20k vertices for a human or quadruped, ~30k for an insect.
  double voxel = 0.014;
  /// Smooth-union (blend) radius of a limb with the rest, as a multiple of its base radius.
  double blend = 1.0;
  /// Mesh the two sides alike: x = 0 becomes a grid plane and the cubes on its negative side
  /// are split into the mirror image of the Kuhn tetrahedra. Off, every cube gets the same
  /// split, and the +x side (A) is sampled about 15% more densely than the −x side
  /// (docs/figure_generator.md, Limits). On, a figure with no asymmetry and `pose_angle_deg`
  /// 0 is meshed as its own mirror image. Off by default: the tests' measured figures are
  /// those of the plain split.
  bool mirror_symmetric_grid = false;
};

/// Ground truth of one limb.
struct Limb {
  /// Pair p (0-based from the head end) has left id 2p and right id 2p+1; the head is
  /// 2 × limb_pairs and the tail 2 × limb_pairs + 1, whether or not they are present.
  int id = -1;
  int pair = -1;      ///< id of the mirror partner, or -1 (unpaired, or partner removed)
  bool left = false;  ///< on the +x side (false for head and tail)
  LimbKind kind = LimbKind::Paired;
  /// Polyline from the attachment point on the spine to the tip; the first segment is the
  /// girdle (shoulder/hip) inside the body.
  std::vector<Vec3> joints;
  double radius_base = 0.0;  ///< tube radius at joints.front(); linear in arc length
  double radius_tip = 0.0;   ///< tube radius at the tip (centre of the round end cap)
  Vec3 tip = Vec3::Zero();   ///< joints.back(); the surface extends radius_tip beyond it
  double length = 0.0;       ///< arc length of `joints`
};

/// A generated figure and its ground truth.
struct Figure {
  SurfaceMesh mesh;  ///< closed, manifold, one component, outward (counter-clockwise) faces
  /// Body axis, from the head end (front/top, spine parameter 0) to the tail end; lies in the
  /// mirror plane x = 0. Head and tail limbs continue it.
  std::vector<Vec3> spine;
  std::vector<double> spine_radius;  ///< body radius per spine point
  std::vector<Limb> limbs;           ///< present limbs only, in id order
  std::vector<std::array<int, 2>> pairs;  ///< (left id, right id) of every pair with both present
  /// Where a curve skeleton should have its end nodes: every limb tip, plus a spine end that
  /// no head, tail or limb covers (e.g. an insect's abdomen without a tail).
  std::vector<Vec3> end_points;
  std::vector<Vec3> claw_tips;  ///< per entry of `claw_limbs` whose limb is present
  double size = 0.0;     ///< largest bounding-box extent of the implicit model
  double voxel = 0.0;    ///< grid spacing used, figure units
  int pose_resamples = 0;  ///< limb poses rejected for touching the body or another limb
  /// Limbs for which even the rest pose was rejected and was kept anyway (0 by design; a
  /// limb may then touch the body or another limb).
  int pose_failures = 0;
  double seconds = 0.0;    ///< wall-clock time of `make_figure`

  /// The limb with this id, or nullptr when absent.
  [[nodiscard]] const Limb* limb(int id) const;
};

/// \brief Builds the figure described by `options`, deterministically for a given seed.
/// \throw InvalidInput when limb_pairs is outside 1..4, voxel outside (0, 0.1], an id in
///        remove_limbs does not exist, or an asymmetry is ≤ -1.
Figure make_figure(const FigureOptions& options = {});

/// A human: upright, 2 pairs (arms, legs) and a head, length asymmetry 0.2, pose 30°.
FigureOptions human_preset(std::uint32_t seed);
/// A quadruped: horizontal, 2 pairs of legs, head and tail, length asymmetry 0.2, pose 30°.
FigureOptions quadruped_preset(std::uint32_t seed);
/// An insect: horizontal, 3 or 4 pairs of legs, head, no tail (so the abdomen end is an end
/// point), length asymmetry 0.2, pose 20°.
FigureOptions insect_preset(std::uint32_t seed, int limb_pairs = 3);

/// For each vertex of `mesh`, a vertex at its mirror image across x = 0 (each coordinate
/// within `tolerance`), or -1 where there is none. On a figure meshed as its own mirror image
/// (`mirror_symmetric_grid`, no asymmetry, `pose_angle_deg` 0) this is the exact ground-truth
/// mirror map.
std::vector<int> mirror_vertices(const SurfaceMesh& mesh, double tolerance);

}  // namespace skelsym::test
