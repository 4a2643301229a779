#pragma once
/// \file
/// The intrinsic reflection a skeleton correspondence defines, as a map of 3D points: a point
/// skinned to a side bone goes to the same arc-length ratio of the partner chain, with its
/// offset expressed in mirrored rotation-minimizing frames; a point skinned to the backbone
/// (or a shared stem) is reflected across the local mirror plane, whose normal is estimated
/// from the matched branches' directions and interpolated along the backbone. This is the
/// per-bone reflection that builds M_R in SIS §5.2.

#include <vector>

#include <Eigen/Core>

#include "skelsym/skeleton/bones.h"
#include "skelsym/skeleton/skeleton_graph.h"
#include "skelsym/symmetrize/skeleton_correspondence.h"

namespace skelsym {

/// Per-bone reflections of a skeleton with a side correspondence.
class SkeletonMirror {
 public:
  /// \param g the (symmetrized) skeleton the points are skinned to; must outlive the mirror
  SkeletonMirror(const SkeletonGraph& g, const SkeletonCorrespondence& c, const BoneSet& bones);

  /// Mirror image of `x` skinned to `bone`, and optionally the reflection's linear part there
  /// (orthogonal, determinant −1; for normals). Returns false (image = x, linear = identity)
  /// for a bone of an unused segment, which has no mirror.
  bool reflect(const Vec3& x, int bone, Vec3& image, Eigen::Matrix3d* linear = nullptr) const;

  /// Refines the mirror planes of the centre (backbone) bones on the surface they carry: per
  /// arc-length bin of the backbone, iterative closest point for the reflection of the
  /// vertices skinned to centre bones onto themselves (`rounds` iterations, the worst third of
  /// the correspondences trimmed), giving each bin a normal and an offset from the skeleton;
  /// nodes interpolate them along the backbone. The limb directions alone tilt the plane when
  /// the limbs are posed asymmetrically (TOSCA cat1, dog0: the torso mirrored 5–9% off).
  /// \param V #V by 3 the surface skinned to this mirror's skeleton
  /// \param vertex_bone #V the bone of each vertex (-1 = none)
  /// \param max_turn_deg a bin stops refining when its normal would turn farther than this from
  ///        its starting plane
  /// \param root_fraction if > 0, a second start: per limb pair, the left-right direction of
  ///        the surface on the inner `root_fraction` of the two chains; per bin the fit with
  ///        the smaller trimmed residual is kept
  /// \param max_bin_vertices a bin's plane is fitted to at most this many of its vertices,
  ///        evenly spaced (0 = all); every centre vertex can still be a partner
  /// \param threads bins fitted in parallel (0 = all hardware threads); no effect on the result
  /// \param needed_nodes if given (#N flags), only the bins that the planes of these nodes
  ///        are interpolated from are fitted: those nodes get the planes (up to the normal's
  ///        sign, which no reflection depends on) of the full refinement, other nodes keep
  ///        their planes unless both of theirs were fitted
  /// \param spin_steps, spin_deg then, per bin, the fit started again from its plane turned
  ///        about the backbone's axis by ±k · spin_deg (k = 1..spin_steps; the start of these
  ///        with the smallest trimmed residual), kept when it ends with a smaller one: the
  ///        rounds settle in the nearest minimum, and a pelvis turned against the chest
  ///        (TOSCA victoria1) is not reached from the limbs' planes (0 = none)
  void refine_centre_planes(const MatX3d& V, const std::vector<int>& vertex_bone, int bins,
                            int rounds, double max_turn_deg, double root_fraction,
                            int max_bin_vertices = 0, int threads = 0,
                            const std::vector<char>* needed_nodes = nullptr, int spin_steps = 0,
                            double spin_deg = 15.0);

  /// Turns the mirror plane of each end of the backbone beyond the outermost limb joins (a
  /// head on its neck, a tail) about that end's axis, to where it fits the end's own surface.
  /// The torso planes are fitted per sixth of the backbone, and the last sixth is mostly
  /// shoulders or hips: a head turned on its neck (TOSCA david1, by about 45°) kept the
  /// torso's plane, and every head vertex was mirrored to the wrong side of the face. Of
  /// `steps` planes through the end's skeleton, evenly spaced about the axis from the outermost
  /// join to the end of P, each is scored by how close the images of the end's vertices land
  /// to the end's own vertices (trimmed mean squared distance, the best 80% kept). A tube (a
  /// tail, a neck) fits every plane through its axis about equally, so of the planes within
  /// `near_best` of the best score the one least turned from the torso's is taken. It replaces
  /// the current planes when its score is lower than theirs by more than `min_gain`; nodes
  /// between the join and the end's vertices (one join radius) blend the two planes.
  /// \param V #V by 3 the surface skinned to this mirror's skeleton
  /// \param vertex_bone #V the bone of each vertex (-1 = none)
  /// \param steps planes searched per end (< 2: none)
  /// \param max_vertices an end is scored on at most this many of its vertices, evenly spaced
  ///        (0 = all); every vertex of the end stays a possible partner
  /// \param threads planes scored in parallel (0 = all hardware threads); no effect on the result
  /// \return the number of ends given a new plane (0–2)
  int refine_end_planes(const MatX3d& V, const std::vector<int>& vertex_bone, int steps,
                        double min_gain, double near_best, int max_vertices = 0, int threads = 0);

  /// For a point skinned to a centre bone beyond the outermost limb joins (a tail or a neck
  /// that P runs into): its image across the body's plane at the nearest of those joins
  /// instead of the bone's own plane. False when the bone is not such a bone. A caller picks
  /// whichever image lands on the surface: a tail bent sideways has a plane turned with it,
  /// which is right for the tail's own vertices but not for the rump skinned to it.
  bool reflect_across_body(const Vec3& x, int bone, Vec3& image, Eigen::Matrix3d* linear = nullptr) const;

  /// For a point skinned to a side bone of a chain leaving the backbone, within `max_ratio`
  /// of the chain's arc length from its inner end (a shoulder, a hip, a shoulder blade): its
  /// image across the torso's plane at that end instead of through the limb's frames. False
  /// for other points. Such a point belongs to the torso as much as to the limb; the limb's
  /// frames turn with the limb's pose, the torso's plane does not, and a caller picks the
  /// image that lands on the surface (TOSCA david1's shoulders, docs/symmetrize.md).
  /// \param chain, ratio if given and true is returned: the point's matched chain and its
  ///        arc-length ratio on it
  bool reflect_limb_root(const Vec3& x, int bone, double max_ratio, Vec3& image,
                         Eigen::Matrix3d* linear = nullptr, int* chain = nullptr,
                         double* ratio = nullptr) const;

  /// Whether a point skinned to `other_bone` can be the mirror partner of one skinned to side
  /// bone `bone`: `other_bone` is a centre bone or on the same matched chain's other side.
  [[nodiscard]] bool may_pair(int bone, int other_bone) const;

  /// Refines, per matched chain, how side A's vertices map onto side B, on the surface: first
  /// the twist of the side-B frames about the chain's axis (the angle, of `steps` evenly
  /// spaced, at which the trimmed mean distance from the images of side A's vertices to side
  /// B's surface is least, kept only if it is lower than without a twist by more than
  /// `min_gain`). Rotation-minimizing frames transported from two independently posed limb
  /// roots can end up turned against each other (TOSCA victoria1's thighs: the front of one
  /// mapped to the back of the other). Then, with that twist, the shift of the image along
  /// the chain (of 2 · `shift_steps` + 1 values in [−max_shift, max_shift], the one with the
  /// least distance): arc-length ratio r on A maps to 1 − (1 − r)(1 − shift) on B, so the
  /// tips stay matched and the inner ends move. The chains start where the skeleton forks,
  /// which need not be where the two limbs start (TOSCA victoria1's legs fork off-centre).
  /// \param V #V by 3 the surface skinned to this mirror's skeleton
  /// \param vertex_bone #V the bone of each vertex (-1 = none)
  /// \param steps twist angles (< 2: no twist search)
  /// \param shift_steps, max_shift the shift search (0: none)
  /// \param threads chains searched in parallel (0 = all hardware threads); no effect on the
  ///        result
  /// \param end_ratio where the outer end starts that refine_chain_ends moves on its own
  ///        (its `min_ratio`): a twist is kept only if it also fits the chain inside that
  ///        ratio better than no twist (1 = no such test)
  /// \return the number of chains given a twist or a shift
  int refine_chains(const MatX3d& V, const std::vector<int>& vertex_bone, int steps,
                    double min_gain, int shift_steps = 0, double max_shift = 0.0, int threads = 0,
                    double end_ratio = 1.0);

  /// Refines, per matched chain, the map of its outer part (chain ratio ≥ `min_ratio`: a
  /// hand, a foot) by a rigid motion of side A's images onto side B's surface (trimmed
  /// iterative closest point, `rounds` at most), kept when it lowers the trimmed mean distance
  /// by more than `min_gain`. The motion is fitted to side A's points below `fit_ratio` (their
  /// digits beyond it articulate on their own; all of them where fewer than 50 lie below it)
  /// and moves the whole outer part. With
  /// `start_shift` > 0 the ICP also starts from the images shifted by ± that many of their
  /// largest standard deviations along each of their principal axes, the best such result
  /// replacing the unshifted one where it is lower by more than `min_gain`. Side B's points
  /// take the inverse motion, so the map stays an involution. Call after refine_chains.
  /// \return the number of chains given a motion
  int refine_chain_ends(const MatX3d& V, const std::vector<int>& vertex_bone, double min_ratio,
                        int rounds, double min_gain, int threads = 0, double fit_ratio = 1.0,
                        double start_shift = 0.0);

  /// What adopt_unused_branches mirrored.
  struct AdoptedBranches {
    int central = 0;   ///< on the mirror plane: their vertices now fit the planes too
    int mirrored = 0;  ///< to one side, onto surface that is there: mirrored only
  };
  /// Unused branches that hang off the backbone (no pair claims them) get the mirror plane of
  /// the backbone node they join. Their vertices, reflected across that plane, are measured
  /// against the branch's spread (the vertices' mean distance from its nodes):
  /// - *central* (a snout, a second end of the head that the backbone does not run through):
  ///   they land on the branch's own surface, the trimmed mean (2/3) distance to the nearest
  ///   of its vertices at most `max_ratio` × the spread. Its vertices then also count for the
  ///   planes (refit them: refine_centre_planes, refine_end_planes);
  /// - *mirrored*: they land on the surface (any of it, the branch's own included) within one
  ///   spread: an unmatched partner is there, as the unused-segment step found when it kept
  ///   the branch, or the branch is nearly central;
  /// - else (a claw with nothing at its mirror image) the branch keeps no mirror.
  /// `max_ratio` 0 adopts nothing. Call after refine_centre_planes and refine_end_planes,
  /// whose planes it reads.
  AdoptedBranches adopt_unused_branches(const MatX3d& V, const std::vector<int>& vertex_bone,
                                        double max_ratio);

  /// Local mirror-plane normal at each backbone node (in backbone order).
  [[nodiscard]] const std::vector<Vec3>& backbone_normals() const { return plane_normal_; }

 private:
  struct Local {
    Vec3 origin, image_origin;
    Eigen::Matrix3d frame, image_frame;  // columns d, u, w
    bool ok = false;
    int chain = -1;      // a side bone's matched chain (-1: a centre bone)
    double ratio = 0.0;  // the point's arc-length ratio on it
    bool side_a = true;
  };
  [[nodiscard]] Local local(const Vec3& x, int bone) const;
  void set_image(Local& L, double shift) const;
  static void apply_twist(Local& L, bool side_a, double twist);
  /// x's image through L (and, if asked, the linear part of that map).
  [[nodiscard]] static Vec3 image_of(const Local& L, const Vec3& x,
                                     Eigen::Matrix3d* linear = nullptr);
  /// x's image across the mirror plane of centre node `node` (false: it has none).
  bool reflect_across_node(int node, const Vec3& x, Vec3& image, Eigen::Matrix3d* linear) const;
  void planes_from_limb_roots(const MatX3d& V, const std::vector<int>& vertex_bone, double root_fraction);

  const SkeletonGraph* g_;
  const SkeletonCorrespondence* c_;
  const BoneSet* bones_;
  std::vector<Vec3> plane_normal_;       // per backbone index
  std::vector<Vec3> node_normal_;        // #N mirror normal for centre nodes
  std::vector<double> node_offset_;      // #N plane offset from the node along node_normal_
  std::vector<double> node_backbone_s_;  // #N backbone arc length of a centre node's root, -1 else
  std::vector<Vec3> node_tangent_;       // #N backbone tangent at a centre node's root
  std::vector<char> adopted_;  // #N unused nodes mirrored as centre (1 central, 2 mirrored only;
                               // adopt_unused_branches)
  [[nodiscard]] int adoption(int node) const;  // adopted_[node], 0 beyond it
  [[nodiscard]] bool centre(int node) const;
  [[nodiscard]] bool fits_plane(int node) const;  // a centre node whose vertices fit the planes
  double backbone_length_ = 0;
  int body_first_ = -1, body_last_ = -1;  // P indices of the outermost limb joins
  std::vector<std::vector<Eigen::Matrix3d>> frames_a_, frames_b_;  // per chain, per chain node
  std::vector<std::vector<double>> arclength_a_, arclength_b_;     // per chain, cumulative
  std::vector<double> twist_;                                      // per chain, radians (B's frames)
  std::vector<double> shift_;  // per chain: A's ratio r maps to B's 1 − (1 − r)(1 − shift)
  // Per chain, the motion y ↦ R y + t of side A's images from chain ratio end_ratio_ on
  // (identity: none); side B's points take its inverse.
  double end_ratio_ = 2.0;
  std::vector<Eigen::Matrix3d> end_R_;
  std::vector<Vec3> end_t_;
  std::vector<char> end_moved_;
};

}  // namespace skelsym
