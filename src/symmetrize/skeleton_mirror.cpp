#include "skelsym/symmetrize/skeleton_mirror.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <numeric>
#include <utility>

#include <Eigen/Geometry>

#include "skelsym/core/exceptions.h"
#include "skelsym/skeleton/skeleton_paths.h"
#include "../detail/parallel.h"

#include <Eigen/Eigenvalues>
#include "../detail/point_tree.h"
#include "../detail/rigid_fit.h"

namespace skelsym {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The side (SideA or SideB) and matched chain of a side bone; role Unused and chain −1 for a
// missing bone, a centre bone or a side node outside every chain.
struct SideChain {
  NodeRole role = NodeRole::Unused;
  int chain = -1;
};
SideChain side_chain(const SkeletonCorrespondence& c, const BoneSet& bones, int bone) {
  if (bone < 0) return {};
  const int probe = bone_probe_node(bones.bones[static_cast<std::size_t>(bone)]);
  const NodeRole role = c.role[probe];
  if ((role != NodeRole::SideA && role != NodeRole::SideB) || c.node_chain[probe] < 0) return {};
  return {role, c.node_chain[probe]};
}

Vec3 pos(const SkeletonGraph& g, int v) { return g.positions.row(v).transpose(); }

// Unit tangents along a polyline of nodes (central differences, one-sided at the ends).
std::vector<Vec3> tangents(const SkeletonGraph& g, const std::vector<int>& path) {
  const std::size_t n = path.size();
  std::vector<Vec3> t(n, Vec3::UnitX());
  if (n < 2) return t;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 d = pos(g, path[std::min(i + 1, n - 1)]) - pos(g, path[i == 0 ? 0 : i - 1]);
    t[i] = d.norm() > 0 ? d.normalized() : (i > 0 ? t[i - 1] : Vec3::UnitX());
  }
  return t;
}

// Rotation-minimizing transport of vector r from (x0, t0) to (x1, t1): the double reflection
// of Wang et al. 2008. An orthogonal map with determinant +1, so frames keep their handedness.
Vec3 transport(const Vec3& r, const Vec3& x0, const Vec3& t0, const Vec3& x1, const Vec3& t1) {
  const Vec3 v1 = x1 - x0;
  const double c1 = v1.squaredNorm();
  if (c1 <= 0) return r;
  const Vec3 rL = r - (2 / c1) * v1.dot(r) * v1;
  const Vec3 tL = t0 - (2 / c1) * v1.dot(t0) * v1;
  const Vec3 v2 = t1 - tL;
  const double c2 = v2.squaredNorm();
  return c2 > 0 ? Vec3(rL - (2 / c2) * v2.dot(rL) * v2) : rL;
}

Vec3 any_perpendicular(const Vec3& t) {
  const Vec3 a = std::abs(t.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return (a - a.dot(t) * t).normalized();
}

// Orthonormal frame (d, u, w) from approximate d and u, with w = sign · d × u.
Eigen::Matrix3d orthonormal(const Vec3& d_in, const Vec3& u_in, double sign) {
  const Vec3 d = d_in.normalized();
  Vec3 u = u_in - u_in.dot(d) * d;
  u = u.norm() > 1e-12 ? u.normalized() : any_perpendicular(d);
  Eigen::Matrix3d F;
  F.col(0) = d, F.col(1) = u, F.col(2) = sign * d.cross(u);
  return F;
}

// Point and frame at arc-length fraction r along a chain with per-node frames and cumulative
// arc length s.
void at_ratio(const SkeletonGraph& g, const std::vector<int>& chain, const std::vector<double>& s,
              const std::vector<Eigen::Matrix3d>& frames, double r, double sign, Vec3& origin, Eigen::Matrix3d& frame) {
  int e = 0;
  double f = 0;
  origin = point_at_ratio(g, chain, s, r, &e, &f);
  const int e1 = std::min(e + 1, static_cast<int>(chain.size()) - 1);
  frame = orthonormal((1 - f) * frames[e].col(0) + f * frames[e1].col(0),
                      (1 - f) * frames[e].col(1) + f * frames[e1].col(1), sign);
}

// How many of n values a trimmed mean keeps: the best four fifths; the worst fifth (joints,
// parts the other side lacks) does not count.
std::size_t trimmed_count(std::size_t n) {
  return static_cast<std::size_t>(0.8 * static_cast<double>(n));
}

// Mean of the best trimmed_count of the values. Infinity for none.
double trimmed_mean(std::vector<double>& d) {
  if (d.empty()) return std::numeric_limits<double>::infinity();
  const auto cut = d.begin() + static_cast<long>(trimmed_count(d.size()));
  std::nth_element(d.begin(), cut, d.end());
  return std::accumulate(d.begin(), cut, 0.0) /
         static_cast<double>(std::max<long>(1, cut - d.begin()));
}

// Early exit of a trimmed_mean score of n values (each ≥ 0) while they come in. After the first
// `seen` of them (in d), the cut − (n − seen) smallest so far, summed, are a lower bound of the
// trimmed sum: at most n − seen of the kept values are still to come, each ≥ 0. True when that
// bound, as a mean, exceeds `bound`, by a margin far above the sums' rounding; the score is
// then sure to exceed it too. Checked at 1/2, 3/4, 7/8, … of the values (`next_check`, which
// this advances), so the checks cost O(n log n) in all.
bool trimmed_mean_exceeds(const std::vector<double>& d, std::size_t seen, std::size_t n,
                          double bound, std::size_t& next_check, std::vector<double>& scratch) {
  if (seen != next_check) return false;
  next_check += (n - next_check + 1) / 2;
  const std::size_t cut = trimmed_count(n);
  const std::size_t unseen = n - seen;
  if (cut <= unseen) return false;
  const std::size_t k = cut - unseen;
  scratch.assign(d.begin(), d.begin() + static_cast<long>(seen));
  std::nth_element(scratch.begin(), scratch.begin() + static_cast<long>(k - 1), scratch.end());
  const double lower =
      std::accumulate(scratch.begin(), scratch.begin() + static_cast<long>(k), 0.0) /
      static_cast<double>(std::max<std::size_t>(1, cut));
  return lower > bound * (1.0 + 1e-9);
}

// A centre vertex in a mirror-plane fit: its point on its bone, and the node there.
struct PlaneMember {
  int v;
  Vec3 origin;
  int node;
};
struct PlaneFit {
  Vec3 normal = Vec3::Zero();
  double offset = 0, cost = 0;
};

// Iterative closest point for the reflection x ↦ x − 2 (w·(x − origin) − offset) w of the
// members onto the rows of V in `tree`, with the worst third of the correspondences left out
// (a body is only roughly symmetric), started from (w, offset): `rounds` at most, stopped
// where the normal would turn farther than `max_turn_deg` from w. Returns the plane with the
// smallest trimmed sum of squared residuals seen.
PlaneFit fit_mirror_plane(const MatX3d& V, const std::vector<PlaneMember>& M,
                          const detail::PointTree& tree, Vec3 w, double offset, int rounds,
                          double max_turn_deg) {
  const Vec3 w0 = w;
  double best_cost = std::numeric_limits<double>::infinity(), best_offset = 0;
  Vec3 best_w = w;
  // The previous round's partners and kept correspondences, in order: when a round finds
  // the same ones, the plane it fits is the one it started from (the same sums in the same
  // order), so every later round would repeat it and the loop stops there.
  std::vector<int> last_partner, partner_id(M.size());
  std::vector<std::size_t> last_kept;
  for (int round = 0; round < rounds; ++round) {
    std::vector<std::pair<double, std::size_t>> residual;
    for (std::size_t i = 0; i < M.size(); ++i) {
      const Vec3 x = V.row(M[i].v).transpose();
      const Vec3 image = x - 2.0 * (w.dot(x - M[i].origin) - offset) * w;
      partner_id[i] = tree.nearest(image);
      residual.push_back({(image - V.row(partner_id[i]).transpose()).squaredNorm(), i});
    }
    std::sort(residual.begin(), residual.end());
    const std::size_t keep = std::max<std::size_t>(10, 2 * residual.size() / 3);
    std::vector<std::size_t> kept(std::min(keep, residual.size()));
    for (std::size_t r = 0; r < kept.size(); ++r) kept[r] = residual[r].second;
    // Keep the plane with the smallest trimmed residual seen (ICP on a discrete surface
    // can creep past the optimum).
    double cost = 0;
    for (std::size_t r = 0; r < keep; ++r) cost += residual[r].first;
    if (cost < best_cost) best_cost = cost, best_w = w, best_offset = offset;
    if (partner_id == last_partner && kept == last_kept) break;
    last_partner = partner_id, last_kept = std::move(kept);
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (std::size_t r = 0; r < keep; ++r) {
      const std::size_t i = residual[r].second;
      const Vec3 d = (V.row(M[i].v) - V.row(partner_id[i])).transpose();
      C += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
    Vec3 w_new = eig.eigenvectors().col(2).normalized();
    if (w_new.dot(w) < 0) w_new = -w_new;
    // A refinement, not a new symmetry: a near-cylindrical torso (a quadruped's) would let
    // the plane drift round its axis, away from the one the limbs indicate.
    if (w_new.dot(w0) < std::cos(max_turn_deg * kPi / 180.0)) break;
    double o = 0;
    for (std::size_t r = 0; r < keep; ++r) {
      const std::size_t i = residual[r].second;
      o += w_new.dot(0.5 * (V.row(M[i].v) + V.row(partner_id[i])).transpose() - M[i].origin);
    }
    w = w_new, offset = o / static_cast<double>(keep);
  }
  PlaneFit fit;
  fit.normal = best_w, fit.offset = best_offset, fit.cost = best_cost;
  return fit;
}

}  // namespace

SkeletonMirror::SkeletonMirror(const SkeletonGraph& g, const SkeletonCorrespondence& c, const BoneSet& bones)
    : g_(&g), c_(&c), bones_(&bones) {
  const int N = g.num_nodes();
  if (static_cast<int>(c.role.size()) != N || static_cast<int>(bones.node_bones.size()) != N)
    throw InvalidInput("SkeletonMirror: correspondence or bones of another skeleton");
  const std::vector<int>& P = c.backbone;
  const std::vector<Vec3> tP = tangents(g, P);
  std::vector<int> ppos(N, -1);
  std::vector<double> s(P.size(), 0.0);
  for (std::size_t i = 0; i < P.size(); ++i) {
    ppos[P[i]] = static_cast<int>(i);
    if (i > 0) s[i] = s[i - 1] + edge_length(g, P[i - 1], P[i]);
  }
  // Rotation-minimizing frame (t, r, t × r) along the backbone.
  std::vector<Vec3> rP(P.size());
  rP[0] = any_perpendicular(tP[0]);
  for (std::size_t i = 1; i < P.size(); ++i)
    rP[i] = transport(rP[i - 1], pos(g, P[i - 1]), tP[i - 1], pos(g, P[i]), tP[i]).normalized();

  // Each pair's left-right direction where it joins the backbone, as an angle in that frame.
  struct Sample { double s, angle, weight; };
  std::vector<Sample> samples;
  std::vector<std::vector<int>> branch_a(c.pairs.size()), branch_b(c.pairs.size());
  for (std::size_t k = 0; k < c.pairs.size(); ++k) {
    std::vector<int> A = shortest_path(g, c.joins[k][0], c.pairs[k].a_node);
    std::vector<int> B = shortest_path(g, c.joins[k][1], c.pairs[k].b_node);
    std::size_t common = 0;
    while (common + 1 < A.size() && common + 1 < B.size() && A[common + 1] == B[common + 1]) ++common;
    A.erase(A.begin(), A.begin() + static_cast<long>(common));
    B.erase(B.begin(), B.begin() + static_cast<long>(common));
    branch_a[k] = A, branch_b[k] = B;
    const int ia = ppos[c.joins[k][0]], ib = ppos[c.joins[k][1]];
    if (ia < 0 || ib < 0) continue;
    body_first_ = body_first_ < 0 ? std::min(ia, ib) : std::min({body_first_, ia, ib});
    body_last_ = std::max({body_last_, ia, ib});
    const int i = (ia + ib) / 2;
    const Vec3 v = point_at_ratio(g, A, 0.2) - point_at_ratio(g, B, 0.2);
    const Vec3 vp = v - v.dot(tP[i]) * tP[i];
    if (vp.norm() <= 1e-12) continue;
    const Vec3 q = tP[i].cross(rP[i]);
    samples.push_back({0.5 * (s[ia] + s[ib]), std::atan2(vp.dot(q), vp.dot(rP[i])), vp.norm()});
  }
  std::stable_sort(samples.begin(), samples.end(), [](const Sample& a, const Sample& b) { return a.s < b.s; });
  // The normal's sign is irrelevant to a reflection: unwrap angles modulo π.
  for (std::size_t k = 1; k < samples.size(); ++k) {
    double a = samples[k].angle;
    while (a - samples[k - 1].angle > kPi / 2) a -= kPi;
    while (a - samples[k - 1].angle < -kPi / 2) a += kPi;
    samples[k].angle = a;
  }
  plane_normal_.assign(P.size(), Vec3::Zero());
  for (std::size_t i = 0; i < P.size(); ++i) {
    double angle = 0;
    if (samples.empty()) {
      angle = 0;
    } else if (s[i] <= samples.front().s) {
      angle = samples.front().angle;
    } else if (s[i] >= samples.back().s) {
      angle = samples.back().angle;
    } else {
      std::size_t k = 0;
      while (samples[k + 1].s < s[i]) ++k;
      const double span = samples[k + 1].s - samples[k].s;
      const double f = span > 0 ? (s[i] - samples[k].s) / span : 0.5;
      angle = (1 - f) * samples[k].angle + f * samples[k + 1].angle;
    }
    const Vec3 q = tP[i].cross(rP[i]);
    plane_normal_[i] = std::cos(angle) * rP[i] + std::sin(angle) * q;
  }
  node_normal_.assign(N, Vec3::Zero());
  node_offset_.assign(N, 0.0);
  node_backbone_s_.assign(N, -1.0);
  node_tangent_.assign(N, Vec3::Zero());
  backbone_length_ = s.empty() ? 0.0 : s.back();
  for (int v = 0; v < N; ++v)
    if (c.role[v] == NodeRole::Centre && c.centre_root[v] >= 0 && ppos[c.centre_root[v]] >= 0) {
      node_normal_[v] = plane_normal_[ppos[c.centre_root[v]]];
      node_backbone_s_[v] = s[ppos[c.centre_root[v]]];
      node_tangent_[v] = tP[ppos[c.centre_root[v]]];
    }

  // Arc lengths of the chains, asked once per reflected point.
  arclength_a_.resize(c.chains.size());
  arclength_b_.resize(c.chains.size());
  for (std::size_t ch = 0; ch < c.chains.size(); ++ch) {
    arclength_a_[ch] = chain_arclength(g, c.chains[ch].a);
    arclength_b_[ch] = chain_arclength(g, c.chains[ch].b);
  }

  // Mirrored rotation-minimizing frames along each pair's two branches, copied into the chains.
  frames_a_.assign(c.chains.size(), {});
  frames_b_.assign(c.chains.size(), {});
  for (std::size_t k = 0; k < c.pairs.size(); ++k) {
    const std::vector<int>& A = branch_a[k];
    const std::vector<int>& B = branch_b[k];
    const int root = c.centre_root[A[0]] >= 0 ? c.centre_root[A[0]] : A[0];
    const int ir = std::max(0, ppos[root]);
    const Vec3 t_root = tP[ir];
    const Vec3 u_root = plane_normal_[ir].cross(tP[ir]);  // in the mirror plane, ⊥ t
    // The branches' first frames start from a direction of the mirror plane (so that the two
    // sides' frames are mirror images): the backbone tangent or the in-plane normal to it,
    // whichever is farther from parallel to *both* branches. A leg hanging along the spine
    // has the tangent nearly parallel to it, and its projection is noise: the frames then
    // rolled differently about the two legs and the legs' surfaces were mirrored to the wrong
    // side of their partner (TOSCA michael0, victoria0).
    const Vec3 ta = tangents(g, A)[0], tb = tangents(g, B)[0];
    auto perpendicular = [](const Vec3& d, const Vec3& t) { return (d - d.dot(t) * t).norm(); };
    const Vec3 reference = std::min(perpendicular(t_root, ta), perpendicular(t_root, tb)) >=
                                   std::min(perpendicular(u_root, ta), perpendicular(u_root, tb))
                               ? t_root
                               : u_root;
    auto frames_along = [&](const std::vector<int>& br, double sign) {
      const std::vector<Vec3> t = tangents(g, br);
      std::vector<Eigen::Matrix3d> F(br.size());
      const Vec3 u = reference - reference.dot(t[0]) * t[0];
      F[0] = orthonormal(t[0], u, sign);
      for (std::size_t i = 1; i < br.size(); ++i) {
        const Vec3 ui = transport(F[i - 1].col(1), pos(g, br[i - 1]), t[i - 1], pos(g, br[i]), t[i]);
        F[i] = orthonormal(t[i], ui, sign);
      }
      return F;
    };
    const std::vector<Eigen::Matrix3d> FA = frames_along(A, 1.0), FB = frames_along(B, -1.0);
    auto copy_into = [&](const std::vector<int>& br, const std::vector<Eigen::Matrix3d>& F,
                         const std::vector<int>& chain, std::vector<Eigen::Matrix3d>& out) {
      if (!out.empty()) return;
      const auto it = std::find(br.begin(), br.end(), chain[0]);
      if (it == br.end()) return;
      const std::size_t start = static_cast<std::size_t>(it - br.begin());
      if (start + chain.size() > br.size()) return;
      out.assign(F.begin() + static_cast<long>(start), F.begin() + static_cast<long>(start + chain.size()));
    };
    for (std::size_t ch = 0; ch < c.chains.size(); ++ch) {
      if (c.chains[ch].pair != static_cast<int>(k)) continue;
      copy_into(A, FA, c.chains[ch].a, frames_a_[ch]);
      copy_into(B, FB, c.chains[ch].b, frames_b_[ch]);
    }
  }
}

// B's frame turned about its first axis (the chain's direction) by `twist`: A → B uses it as
// the image frame, B → A as the source frame, so the map stays an involution.
void SkeletonMirror::apply_twist(Local& L, bool side_a, double twist) {
  if (twist == 0.0) return;
  Eigen::Matrix3d Rx = Eigen::Matrix3d::Identity();
  Rx(1, 1) = Rx(2, 2) = std::cos(twist);
  Rx(2, 1) = std::sin(twist), Rx(1, 2) = -std::sin(twist);
  (side_a ? L.image_frame : L.frame) = (side_a ? L.image_frame : L.frame) * Rx;
}

// The image point and frame (untwisted) of a chain point at L.ratio, the image's place
// shifted along the chain: ratio r on A is 1 − (1 − r)(1 − shift) on B, so the tips stay
// matched and the map stays an involution.
void SkeletonMirror::set_image(Local& L, double shift) const {
  const MatchedChain& ch = c_->chains[static_cast<std::size_t>(L.chain)];
  const double r = L.ratio;
  const double r_image = shift == 0.0 ? r
                         : L.side_a   ? 1.0 - (1.0 - r) * (1.0 - shift)
                                      : 1.0 - (1.0 - r) / (1.0 - shift);
  at_ratio(*g_, L.side_a ? ch.b : ch.a, L.side_a ? arclength_b_[L.chain] : arclength_a_[L.chain],
           L.side_a ? frames_b_[L.chain] : frames_a_[L.chain], r_image, L.side_a ? -1.0 : 1.0,
           L.image_origin, L.image_frame);
}

SkeletonMirror::Local SkeletonMirror::local(const Vec3& x, int bone) const {
  Local L;
  const SkeletonGraph& g = *g_;
  const SkeletonCorrespondence& c = *c_;
  const Bone& b = bones_->bones.at(static_cast<std::size_t>(bone));
  const BonePoint bp = closest_on_bone(g, b, x);
  const int best = bp.segment;
  const double best_f = bp.fraction;
  const int n0 = b.nodes[best], n1 = b.nodes[std::min<std::size_t>(best + 1, b.nodes.size() - 1)];
  const int probe = bone_probe_node(b);
  const NodeRole role = centre(probe) ? NodeRole::Centre : c.role[probe];
  if (role == NodeRole::Unused) return L;
  if (role == NodeRole::Centre) {
    const Vec3 o = (1 - best_f) * pos(g, n0) + best_f * pos(g, n1);
    Vec3 w = (1 - best_f) * node_normal_[n0] + best_f * node_normal_[n1];
    if (w.norm() < 1e-12) return L;
    const double offset = (1 - best_f) * node_offset_[n0] + best_f * node_offset_[n1];
    w.normalize();
    L.origin = L.image_origin = o + offset * w;
    L.frame = Eigen::Matrix3d::Identity();
    L.image_frame = Eigen::Matrix3d::Identity() - 2 * w * w.transpose();
    L.ok = true;
    return L;
  }
  const int chain = c.node_chain[probe];
  if (chain < 0 || frames_a_[chain].empty() || frames_b_[chain].empty()) return L;
  auto ratio = [&](int n) { return c.node_chain[n] == chain ? c.node_ratio[n] : 0.0; };
  const double r = (1 - best_f) * ratio(n0) + best_f * ratio(n1);
  const MatchedChain& ch = c.chains[chain];
  const bool side_a = role == NodeRole::SideA;
  at_ratio(g, side_a ? ch.a : ch.b, side_a ? arclength_a_[chain] : arclength_b_[chain],
           side_a ? frames_a_[chain] : frames_b_[chain], r, side_a ? 1.0 : -1.0, L.origin, L.frame);
  L.chain = chain, L.ratio = r, L.side_a = side_a;
  const double shift = static_cast<std::size_t>(chain) < shift_.size()
                           ? shift_[static_cast<std::size_t>(chain)]
                           : 0.0;
  set_image(L, shift);
  L.ok = true;
  const double twist = static_cast<std::size_t>(chain) < twist_.size() ? twist_[static_cast<std::size_t>(chain)] : 0.0;
  apply_twist(L, side_a, twist);
  return L;
}

int SkeletonMirror::refine_chains(const MatX3d& V, const std::vector<int>& vertex_bone, int steps,
                                  double min_gain, int shift_steps, double max_shift, int threads,
                                  double end_ratio) {
  const SkeletonCorrespondence& c = *c_;
  const std::size_t nc = c.chains.size();
  twist_.assign(nc, 0.0);
  shift_.assign(nc, 0.0);
  const bool shifts = shift_steps >= 1 && max_shift > 0.0;
  if ((steps < 2 && !shifts) || static_cast<std::size_t>(V.rows()) != vertex_bone.size()) return 0;
  std::vector<std::vector<int>> on_a(nc), on_b(nc);
  for (int v = 0; v < static_cast<int>(V.rows()); ++v) {
    const SideChain sc = side_chain(c, *bones_, vertex_bone[static_cast<std::size_t>(v)]);
    if (sc.chain < 0) continue;
    (sc.role == NodeRole::SideA ? on_a : on_b)[static_cast<std::size_t>(sc.chain)].push_back(v);
  }
  // Chains are independent: a chain's search sets and reads only its own twist_ and shift_
  // entries.
  detail::parallel_for(nc, threads, [&](std::size_t ch) {
    if (on_a[ch].size() < 50 || on_b[ch].size() < 50) return;
    const detail::PointTree tree(V, on_b[ch]);
    // The samples' frames without a twist, found once (the bone point and both chains'
    // frames do not depend on it); each angle then only turns the image frame, as local()
    // would.
    std::vector<int> sample;
    std::vector<Local> untwisted;
    const std::size_t stride = std::max<std::size_t>(1, on_a[ch].size() / 400);
    for (std::size_t i = 0; i < on_a[ch].size(); i += stride) {
      const int v = on_a[ch][i];
      const Local L = local(V.row(v).transpose(), vertex_bone[static_cast<std::size_t>(v)]);
      if (!L.ok) continue;
      sample.push_back(v);
      untwisted.push_back(L);
    }
    // The samples inside the outer end (`end_ratio`), for the twist's second test below.
    std::vector<std::size_t> all(sample.size()), inner;
    for (std::size_t i = 0; i < sample.size(); ++i) {
      all[i] = i;
      if (untwisted[i].ratio < end_ratio) inner.push_back(i);
    }
    // How far side A's sampled vertices (`which` of them) land from side B's surface (trimmed
    // mean) once `adjust` has set each sample's image frame; +inf as soon as it is sure to
    // exceed `bound` (the best so far: only a lower score changes a choice below, so the
    // choices are the same), or when there are none.
    std::vector<double> scratch;
    auto surface_fit = [&](auto&& adjust, double bound, const std::vector<std::size_t>& which) {
      const std::size_t n = which.size();
      std::vector<double> d;
      d.reserve(n);
      std::size_t next_check = n / 2;
      for (std::size_t k = 0; k < n; ++k) {
        const std::size_t i = which[k];
        Local L = untwisted[i];
        adjust(L);
        const Vec3 image = image_of(L, V.row(sample[i]).transpose());
        d.push_back((V.row(tree.nearest(image)).transpose() - image).norm());
        if (trimmed_mean_exceeds(d, k + 1, n, bound, next_check, scratch))
          return std::numeric_limits<double>::infinity();
      }
      return trimmed_mean(d);
    };
    constexpr double kNoBound = std::numeric_limits<double>::infinity();
    if (steps >= 2) {
      auto twisted = [&](double angle, double bound, const std::vector<std::size_t>& which) {
        return surface_fit([&](Local& L) { apply_twist(L, true, angle); }, bound, which);
      };
      const double base = twisted(0.0, kNoBound, all);
      double best = base, best_angle = 0.0;
      for (int k = 1; k < steps; ++k) {
        const double angle = 2.0 * kPi * k / steps;
        const double c_k = twisted(angle, best, all);
        if (c_k < best) best = c_k, best_angle = angle;
      }
      // The outer end (a hand) can dominate the fit: michael1's flat hands, posed apart,
      // chose a twist of -30° that turned both arms 30-40° off the ground truth (TOSCA-full
      // michael1 83.8%; 87.5% untwisted). A twist turns the whole chain's frames, so it must
      // fit the part inside `end_ratio` too, which the end's own motion does not move.
      bool inner_fits = true;
      if (best_angle != 0.0 && end_ratio < 1.0 && !inner.empty()) {
        const double untwisted_fit = twisted(0.0, kNoBound, inner);
        inner_fits = twisted(best_angle, untwisted_fit, inner) < untwisted_fit;
      }
      twist_[ch] = best < (1.0 - min_gain) * base && inner_fits ? best_angle : 0.0;
    }
    if (!shifts) return;
    // Then the image's place along the chain, with that twist. The two chains' inner ends are
    // where the skeleton forks, which need not be where the limbs start (TOSCA victoria1's
    // legs fork off-centre: B's thigh mapped 5–7% of the leg farther out on A than the ground
    // truth). Only the image frame moves with the shift; the samples' own frames stay.
    auto shifted = [&](double shift, double bound) {
      return surface_fit(
          [&](Local& L) {
            set_image(L, shift);
            apply_twist(L, true, twist_[ch]);
          },
          bound, all);
    };
    double best_shift_cost = shifted(0.0, kNoBound), best_shift = 0.0;
    for (int k = -shift_steps; k <= shift_steps; ++k) {
      if (k == 0) continue;
      const double shift = max_shift * k / shift_steps;
      const double c_k = shifted(shift, best_shift_cost);
      if (c_k < best_shift_cost) best_shift_cost = c_k, best_shift = shift;
    }
    shift_[ch] = best_shift;
  });
  int changed = 0;
  for (std::size_t ch = 0; ch < nc; ++ch) changed += twist_[ch] != 0.0 || shift_[ch] != 0.0;
  return changed;
}

bool SkeletonMirror::reflect_across_body(const Vec3& x, int bone, Vec3& image, Eigen::Matrix3d* linear) const {
  if (body_first_ < 0 || bone < 0) return false;
  const SkeletonGraph& g = *g_;
  const SkeletonCorrespondence& c = *c_;
  const Bone& b = bones_->bones.at(static_cast<std::size_t>(bone));
  const int probe = bone_probe_node(b);
  if (!centre(probe)) return false;
  const BonePoint bp = closest_on_bone(g, b, x);
  const int n = b.nodes[static_cast<std::size_t>(bp.segment)];
  const double sv = node_backbone_s_[n];
  if (sv < 0) return false;
  const std::vector<int>& P = c.backbone;
  const int first = P[static_cast<std::size_t>(body_first_)], last = P[static_cast<std::size_t>(body_last_)];
  const int at = sv < node_backbone_s_[first] ? first : sv > node_backbone_s_[last] ? last : -1;
  return at >= 0 && reflect_across_node(at, x, image, linear);
}

bool SkeletonMirror::reflect_across_node(int node, const Vec3& x, Vec3& image,
                                         Eigen::Matrix3d* linear) const {
  if (node_normal_[node].norm() < 1e-12) return false;
  const Vec3 w = node_normal_[node].normalized();
  const Vec3 o = pos(*g_, node) + node_offset_[node] * w;
  const Eigen::Matrix3d M = Eigen::Matrix3d::Identity() - 2 * w * w.transpose();
  image = o + M * (x - o);
  if (linear) *linear = M;
  return true;
}

bool SkeletonMirror::reflect_limb_root(const Vec3& x, int bone, double max_ratio, Vec3& image,
                                       Eigen::Matrix3d* linear, int* chain_out,
                                       double* ratio_out) const {
  if (bone < 0 || !(max_ratio > 0)) return false;
  const SkeletonGraph& g = *g_;
  const SkeletonCorrespondence& c = *c_;
  const Bone& b = bones_->bones.at(static_cast<std::size_t>(bone));
  const int probe = bone_probe_node(b);
  const NodeRole role = c.role[probe];
  if (role != NodeRole::SideA && role != NodeRole::SideB) return false;
  const int chain = c.node_chain[probe];
  if (chain < 0 || c.chains[static_cast<std::size_t>(chain)].parent >= 0) return false;
  const BonePoint bp = closest_on_bone(g, b, x);
  const int n = b.nodes[static_cast<std::size_t>(bp.segment)];
  if (c.node_chain[n] != chain || c.node_ratio[n] > max_ratio) return false;
  const MatchedChain& ch = c.chains[static_cast<std::size_t>(chain)];
  if (!reflect_across_node(role == NodeRole::SideA ? ch.a[0] : ch.b[0], x, image, linear))
    return false;  // a centre node without a plane
  if (chain_out) *chain_out = chain;
  if (ratio_out) *ratio_out = c.node_ratio[n];
  return true;
}

int SkeletonMirror::adoption(int node) const {
  const auto n = static_cast<std::size_t>(node);
  return n < adopted_.size() ? adopted_[n] : 0;
}

bool SkeletonMirror::centre(int node) const {
  return c_->role[static_cast<std::size_t>(node)] == NodeRole::Centre || adoption(node) > 0;
}

bool SkeletonMirror::fits_plane(int node) const {
  return c_->role[static_cast<std::size_t>(node)] == NodeRole::Centre || adoption(node) == 1;
}

SkeletonMirror::AdoptedBranches SkeletonMirror::adopt_unused_branches(
    const MatX3d& V, const std::vector<int>& vertex_bone, double max_ratio) {
  const SkeletonGraph& g = *g_;
  const SkeletonCorrespondence& c = *c_;
  const int N = g.num_nodes();
  adopted_.assign(static_cast<std::size_t>(N), 0);
  AdoptedBranches out;
  if (!(max_ratio > 0) || static_cast<std::size_t>(V.rows()) != vertex_bone.size()) return out;
  // Each unused node's way to the backbone (breadth first from the backbone through unused
  // nodes), and its branch: the node next to the backbone on that way. So a branch is unused
  // all along (a pair's chains are not).
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(N));
  for (const auto& e : g.edges) adj[e[0]].push_back(e[1]), adj[e[1]].push_back(e[0]);
  std::vector<int> toward(static_cast<std::size_t>(N), -1), order;
  std::vector<char> seen(static_cast<std::size_t>(N), 0);
  for (const int v : c.backbone) seen[v] = 1, order.push_back(v);
  for (std::size_t i = 0; i < order.size(); ++i)
    for (const int w : adj[order[i]])
      if (!seen[w] && c.role[w] == NodeRole::Unused)
        seen[w] = 1, toward[w] = order[i], order.push_back(w);
  std::vector<int> branch(static_cast<std::size_t>(N), -1);  // first node off the backbone
  for (const int v : order)
    if (toward[v] >= 0) branch[v] = c.role[toward[v]] == NodeRole::Centre ? v : branch[toward[v]];
  std::vector<std::vector<int>> members(static_cast<std::size_t>(N));
  for (int v = 0; v < static_cast<int>(V.rows()); ++v) {
    const int b = vertex_bone[static_cast<std::size_t>(v)];
    if (b < 0) continue;
    const int probe = bone_probe_node(bones_->bones[static_cast<std::size_t>(b)]);
    if (c.role[probe] == NodeRole::Unused && branch[probe] >= 0)
      members[branch[probe]].push_back(v);
  }
  std::unique_ptr<detail::PointTree> surface;  // all vertices, built when first needed
  for (int first = 0; first < N; ++first) {
    const std::vector<int>& M = members[static_cast<std::size_t>(first)];
    if (branch[first] != first || M.size() < 10) continue;
    const int root = toward[first];
    if (node_normal_[root].norm() < 1e-12) continue;
    std::vector<int> nodes;
    for (int v = 0; v < N; ++v)
      if (branch[v] == first) nodes.push_back(v);
    const detail::PointTree tree(V, M);
    std::vector<Vec3> images(M.size());
    std::vector<double> miss, spread;
    for (std::size_t i = 0; i < M.size(); ++i) {
      const Vec3 x = V.row(M[i]).transpose();
      Vec3& image = images[i];
      reflect_across_node(root, x, image, nullptr);
      miss.push_back((V.row(tree.nearest(image)).transpose() - image).norm());
      double d = (x - pos(g, root)).norm();
      for (const int n : nodes) d = std::min(d, (x - pos(g, n)).norm());
      spread.push_back(d);
    }
    const double radius =
        std::accumulate(spread.begin(), spread.end(), 0.0) / static_cast<double>(spread.size());
    const double fit = trimmed_mean(miss);
    if (!(radius > 0)) continue;
    const bool central = fit <= max_ratio * radius;
    if (!central) {
      if (!surface) surface = std::make_unique<detail::PointTree>(V);
      std::vector<double> gap;
      for (const Vec3& image : images)
        gap.push_back((V.row(surface->nearest(image)).transpose() - image).norm());
      if (trimmed_mean(gap) > radius) continue;
    }
    const Vec3 w = node_normal_[root].normalized();
    for (const int v : nodes) {
      adopted_[static_cast<std::size_t>(v)] = central ? 1 : 2;
      node_normal_[v] = node_normal_[root];
      node_offset_[v] = node_offset_[root] + w.dot(pos(g, root) - pos(g, v));  // the same plane
      node_backbone_s_[v] = node_backbone_s_[root];
      node_tangent_[v] = node_tangent_[root];
    }
    ++(central ? out.central : out.mirrored);
  }
  return out;
}

bool SkeletonMirror::may_pair(int bone, int other_bone) const {
  const SideChain own = side_chain(*c_, *bones_, bone),
                  other = side_chain(*c_, *bones_, other_bone);
  if (own.chain < 0) return false;
  if (other.chain < 0)
    return other_bone >= 0 &&
           centre(bone_probe_node(bones_->bones[static_cast<std::size_t>(other_bone)]));
  return other.chain == own.chain && other.role != own.role;
}

bool SkeletonMirror::reflect(const Vec3& x, int bone, Vec3& image, Eigen::Matrix3d* linear) const {
  const Local L = local(x, bone);
  if (!L.ok) {
    image = x;
    if (linear) linear->setIdentity();
    return false;
  }
  // A centre point (L.chain < 0) reads nothing of the chains', which refine_chain_ends may
  // be setting meanwhile (symmetrize runs it beside the torso's planes).
  const auto ch = static_cast<std::size_t>(L.chain);
  if (L.chain >= 0 && L.ratio >= end_ratio_ && ch < end_moved_.size() && end_moved_[ch]) {
    const Eigen::Matrix3d& R = end_R_[ch];
    const Vec3& t = end_t_[ch];
    if (L.side_a) {
      image = R * image_of(L, x, linear) + t;
      if (linear) *linear = R * *linear;
    } else {
      // The inverse: undo the motion, then map back as before.
      const Vec3 x0 = R.transpose() * (x - t);
      const Local L0 = local(x0, bone);
      if (!L0.ok) {
        image = image_of(L, x, linear);
        return true;
      }
      image = image_of(L0, x0, linear);
      if (linear) *linear = *linear * R.transpose();
    }
    return true;
  }
  image = image_of(L, x, linear);
  return true;
}

int SkeletonMirror::refine_chain_ends(const MatX3d& V, const std::vector<int>& vertex_bone,
                                      double min_ratio, int rounds, double min_gain, int threads,
                                      double fit_ratio, double start_shift) {
  const SkeletonCorrespondence& c = *c_;
  const std::size_t nc = c.chains.size();
  end_R_.assign(nc, Eigen::Matrix3d::Identity());
  end_t_.assign(nc, Vec3::Zero());
  end_moved_.assign(nc, 0);
  end_ratio_ = min_ratio;
  if (rounds < 1 || !(min_ratio < 1.0) || static_cast<std::size_t>(V.rows()) != vertex_bone.size())
    return 0;
  // Side B's surface a little below the outer part too (an image may land there); only bones
  // reaching that far are looked at.
  const double reach = min_ratio - 0.1;
  std::vector<char> outer_bone(bones_->bones.size(), 0);
  for (std::size_t b = 0; b < bones_->bones.size(); ++b)
    for (const int n : bones_->bones[b].nodes) outer_bone[b] |= c.node_ratio[n] >= reach;
  std::vector<std::vector<int>> on_a(nc), on_b(nc);
  for (int v = 0; v < static_cast<int>(V.rows()); ++v) {
    const int bone = vertex_bone[static_cast<std::size_t>(v)];
    if (bone < 0 || !outer_bone[static_cast<std::size_t>(bone)]) continue;
    const SideChain sc = side_chain(c, *bones_, bone);
    if (sc.chain < 0) continue;
    (sc.role == NodeRole::SideA ? on_a : on_b)[static_cast<std::size_t>(sc.chain)].push_back(v);
  }
  // Chains are independent: each sets only its own entries.
  detail::parallel_for(nc, threads, [&](std::size_t ch) {
    // Side A's outer vertices below fit_ratio (about 500 at most, evenly spaced; 1500 gave the
    // same TOSCA scores) and their images so far. Fingers posed differently on the two hands
    // fit each other best shifted by a finger: with them, TOSCA-full michael1's hands settled
    // there, a trimmed distance of 0.38 where the ground truth's best rigid motion has 0.77.
    // Without the chain's outer tenth, the palms decide (docs/symmetrize.md).
    std::vector<Vec3> P, P_in;
    const std::size_t stride = std::max<std::size_t>(1, on_a[ch].size() / 500);
    for (std::size_t i = 0; i < on_a[ch].size(); i += stride) {
      const int v = on_a[ch][i];
      const Vec3 x = V.row(v).transpose();
      const Local L = local(x, vertex_bone[static_cast<std::size_t>(v)]);
      if (!L.ok || L.ratio < min_ratio) continue;
      P.push_back(image_of(L, x));
      if (L.ratio < fit_ratio || fit_ratio >= 1.0) P_in.push_back(P.back());
    }
    std::vector<int> target;
    for (const int v : on_b[ch]) {
      const Local L = local(V.row(v).transpose(), vertex_bone[static_cast<std::size_t>(v)]);
      if (L.ok && L.ratio >= reach) target.push_back(v);
    }
    if (P.size() < 50 || target.size() < 50) return;
    const detail::PointTree tree(V, target);
    // Where the part below fit_ratio has too few samples (a foot whose vertices lie mostly
    // beyond it), the whole outer part is fitted.
    const std::vector<Vec3>& X = P_in.size() >= 50 ? P_in : P;
    std::vector<std::pair<double, std::size_t>> residual(X.size());
    std::vector<Vec3> Q(X.size()), Y, Z;
    std::vector<int> partner(X.size()), last_partner;
    std::vector<std::size_t> kept, last_kept;
    struct Motion {
      Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
      Vec3 t = Vec3::Zero();
      double start = 0, cost = std::numeric_limits<double>::infinity();  // trimmed distances
    };
    // Trimmed ICP from the motion y ↦ y + t0; the round with the lowest trimmed distance kept.
    auto icp = [&](const Eigen::Matrix3d& R0, const Vec3& t0, int max_rounds) {
      Motion m;
      Eigen::Matrix3d R = R0;
      Vec3 t = t0;
      last_partner.clear(), last_kept.clear();
      for (int round = 0; round <= max_rounds; ++round) {
        for (std::size_t i = 0; i < X.size(); ++i) {
          const Vec3 y = R * X[i] + t;
          partner[i] = tree.nearest(y);
          Q[i] = V.row(partner[i]).transpose();
          residual[i] = {(Q[i] - y).squaredNorm(), i};
        }
        std::sort(residual.begin(), residual.end());
        const std::size_t keep = std::max<std::size_t>(10, 4 * residual.size() / 5);
        kept.resize(keep);
        double cost = 0;
        for (std::size_t r = 0; r < keep; ++r)
          cost += std::sqrt(residual[r].first), kept[r] = residual[r].second;
        cost /= static_cast<double>(keep);
        if (round == 0) m.start = cost;
        if (cost < m.cost) m.cost = cost, m.R = R, m.t = t;
        // The motion is fitted to the kept pairs alone (from X, not from the last motion): the
        // same pairs as last round give the same motion, and so every later round.
        if (round == max_rounds || (partner == last_partner && kept == last_kept)) break;
        last_partner = partner, last_kept = kept;
        // Kabsch: the rigid motion taking the kept X onto their Q best.
        Y.clear(), Z.clear();
        for (const std::size_t i : kept) Y.push_back(X[i]), Z.push_back(Q[i]);
        Vec3 pm, qm;
        R = detail::best_rotation(Y, Z, pm, qm);
        t = qm - R * pm;
      }
      return m;
    };
    Motion best = icp(Eigen::Matrix3d::Identity(), Vec3::Zero(), rounds);
    const double base = best.start;  // the images as they are
    // ICP from the images as they are can stall where a foot's or a hoof's images lie beside
    // the partner's (TOSCA gorilla, horse5). So it also starts from the images shifted by
    // ±start_shift × their largest standard deviation along each of their principal axes; the
    // best of these replaces the unshifted result only where it fits better by more than
    // min_gain, since a hand's fingers fit each other shifted by a finger, too (david1).
    if (start_shift > 0) {
      Vec3 c = Vec3::Zero();
      for (const Vec3& y : X) c += y;
      c /= static_cast<double>(X.size());
      Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
      for (const Vec3& y : X) C += (y - c) * (y - c).transpose();
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> axes(C);
      const double step = start_shift * std::sqrt(std::max(0.0, axes.eigenvalues()(2)));
      // Each shifted start runs a few rounds, and the best goes on for the rest: ranked after
      // 3, 6 or all 20 rounds, the same start won on every TOSCA shape (the same scores), and
      // all 20 each took camel's reflection stage 7 ms longer.
      constexpr int kRankingRounds = 6;
      const int ranking = std::min(rounds, kRankingRounds);
      Motion shifted;
      for (int a = 0; a < 3; ++a)
        for (const double sign : {-1.0, 1.0}) {
          const Motion m =
              icp(Eigen::Matrix3d::Identity(), sign * step * axes.eigenvectors().col(a), ranking);
          if (m.cost < shifted.cost) shifted = m;
        }
      if (ranking < rounds) {
        const Motion more = icp(shifted.R, shifted.t, rounds - ranking);
        if (more.cost < shifted.cost) shifted = more;
      }
      if (shifted.cost < (1.0 - min_gain) * best.cost) best = shifted;
    }
    if (best.cost < (1.0 - min_gain) * base)
      end_R_[ch] = best.R, end_t_[ch] = best.t, end_moved_[ch] = 1;
  });
  return static_cast<int>(std::count(end_moved_.begin(), end_moved_.end(), 1));
}

Vec3 SkeletonMirror::image_of(const Local& L, const Vec3& x, Eigen::Matrix3d* linear) {
  const Eigen::Matrix3d M = L.image_frame * L.frame.transpose();
  if (linear) *linear = M;
  return L.image_origin + M * (x - L.origin);
}

// The left-right direction at each limb pair's join from the surface: the centroid of the
// vertices on the inner `root_fraction` of side A's chain minus side B's. The skeleton's own
// estimate (branch points at 20%) follows how the limbs are posed; the roots' surface does not
// (TOSCA wolf0, dog0: the torso planes were tilted 14–22° from the true one).
void SkeletonMirror::planes_from_limb_roots(const MatX3d& V, const std::vector<int>& vertex_bone, double root_fraction) {
  const SkeletonGraph& g = *g_;
  const SkeletonCorrespondence& c = *c_;
  const std::size_t nc = c.chains.size();
  std::vector<Vec3> sum_a(nc, Vec3::Zero()), sum_b(nc, Vec3::Zero());
  std::vector<int> count_a(nc, 0), count_b(nc, 0);
  for (int v = 0; v < static_cast<int>(V.rows()); ++v) {
    const SideChain sc = side_chain(c, *bones_, vertex_bone[static_cast<std::size_t>(v)]);
    const int chain = sc.chain;
    const NodeRole role = sc.role;
    if (chain < 0 || c.chains[static_cast<std::size_t>(chain)].parent >= 0) continue;
    const Bone& bone = bones_->bones[static_cast<std::size_t>(vertex_bone[static_cast<std::size_t>(v)])];
    const BonePoint bp = closest_on_bone(g, bone, V.row(v).transpose());
    const int node = bone.nodes[static_cast<std::size_t>(bp.segment)];
    if (c.node_chain[node] != chain || c.node_ratio[node] > root_fraction) continue;
    if (role == NodeRole::SideA) sum_a[chain] += V.row(v).transpose(), ++count_a[chain];
    else sum_b[chain] += V.row(v).transpose(), ++count_b[chain];
  }
  struct Sample { double s; Vec3 d; };
  std::vector<Sample> samples;
  for (std::size_t k = 0; k < nc; ++k) {
    const MatchedChain& ch = c.chains[k];
    if (count_a[k] < 10 || count_b[k] < 10) continue;
    const double sa = node_backbone_s_[ch.a[0]], sb = node_backbone_s_[ch.b[0]];
    if (sa < 0 || sb < 0) continue;
    samples.push_back({0.5 * (sa + sb), sum_a[k] / count_a[k] - sum_b[k] / count_b[k]});
  }
  if (samples.empty()) return;
  std::stable_sort(samples.begin(), samples.end(), [](const Sample& x, const Sample& y) { return x.s < y.s; });
  for (int v = 0; v < g.num_nodes(); ++v) {
    const double sv = node_backbone_s_[v];
    if (sv < 0 || node_normal_[v].norm() < 1e-12) continue;
    Vec3 d;
    if (sv <= samples.front().s) d = samples.front().d;
    else if (sv >= samples.back().s) d = samples.back().d;
    else {
      std::size_t k = 0;
      while (samples[k + 1].s < sv) ++k;
      const double span = samples[k + 1].s - samples[k].s;
      const double f = span > 0 ? (sv - samples[k].s) / span : 0.5;
      d = (1 - f) * samples[k].d + f * samples[k + 1].d;
    }
    const Vec3& t = node_tangent_[v];
    const Vec3 n = d - d.dot(t) * t;
    if (n.norm() > 1e-12) node_normal_[v] = n.normalized();
  }
}

int SkeletonMirror::refine_end_planes(const MatX3d& V, const std::vector<int>& vertex_bone,
                                      int steps, double min_gain, double near_best,
                                      int max_vertices, int threads) {
  const SkeletonCorrespondence& c = *c_;
  const std::vector<int>& P = c.backbone;
  if (steps < 2 || body_first_ < 0 || body_last_ < 0 || P.size() < 2) return 0;
  const SkeletonGraph& g = *g_;
  const int nn = g.num_nodes();
  int turned = 0;
  for (const bool front : {true, false}) {
    const int join = P[static_cast<std::size_t>(front ? body_first_ : body_last_)];
    const int end = front ? P.front() : P.back();
    if (join == end || node_normal_[join].norm() < 1e-12) continue;
    const double s_join = node_backbone_s_[join];
    const double margin = g.radius.size() == nn ? g.radius[join] : 0.0;
    auto beyond = [&](int n, double by) {
      const double s = node_backbone_s_[n];
      return s >= 0 && (front ? s < s_join - by : s > s_join + by);
    };
    // The end's vertices: skinned to centre bones, at nodes more than a join radius beyond it.
    std::vector<int> ids;
    std::vector<Vec3> origin;
    for (int v = 0; v < static_cast<int>(V.rows()); ++v) {
      const int b = vertex_bone[static_cast<std::size_t>(v)];
      if (b < 0) continue;
      const Bone& bone = bones_->bones[static_cast<std::size_t>(b)];
      if (!fits_plane(bone_probe_node(bone))) continue;
      const BonePoint bp = closest_on_bone(g, bone, V.row(v).transpose());
      if (!beyond(bone.nodes[static_cast<std::size_t>(bp.segment)], margin)) continue;
      ids.push_back(v);
      origin.push_back(bp.point);
    }
    if (ids.size() < 50) continue;
    const Vec3 t = (pos(g, end) - pos(g, join)).normalized();
    Vec3 w0 = node_normal_[join] - node_normal_[join].dot(t) * t;
    if (!t.allFinite() || w0.norm() < 1e-6) continue;
    w0.normalize();
    const detail::PointTree tree(V, ids);
    // Scored on at most `max_vertices` of them, evenly spaced (all stay possible partners).
    const std::size_t n_scored = max_vertices > 0
                                     ? std::min(static_cast<std::size_t>(max_vertices), ids.size())
                                     : ids.size();
    std::vector<std::size_t> scored(n_scored);
    for (std::size_t q = 0; q < n_scored; ++q) scored[q] = q * ids.size() / n_scored;
    // How well a mirror fits the end: the trimmed mean squared distance from its vertices'
    // images to its own vertices. `image(i, x)` is the image of vertex ids[i].
    //
    // With `bound`, the scoring stops (+inf) once the score is sure to exceed *bound
    // (trimmed_mean_exceeds).
    auto fit = [&](const auto& image, const std::function<double()>* bound = nullptr) {
      const std::size_t n = scored.size();
      std::vector<double> d2, seen;
      d2.reserve(n);
      std::size_t next_check = n / 2;
      for (std::size_t q = 0; q < n; ++q) {
        const std::size_t i = scored[q];
        const Vec3 y = image(i, Vec3(V.row(ids[i]).transpose()));
        d2.push_back((V.row(tree.nearest(y)).transpose() - y).squaredNorm());
        if (bound && q + 1 == next_check &&
            trimmed_mean_exceeds(d2, q + 1, n, (*bound)(), next_check, seen))
          return std::numeric_limits<double>::infinity();
      }
      return trimmed_mean(d2);
    };
    // The reflection across the plane with normal w through each vertex's bone point.
    auto across = [&origin](const Vec3& w) {
      return [&origin, w](std::size_t i, const Vec3& x) -> Vec3 {
        return x - 2.0 * w.dot(x - origin[i]) * w;
      };
    };
    const double current = fit([&](std::size_t i, const Vec3& x) {
      Vec3 y;
      return reflect(x, vertex_bone[static_cast<std::size_t>(ids[i])], y) ? y : x;
    });
    // Planes through the end's skeleton (offset 0 from each vertex's bone point), their
    // normals turned about the axis over half a turn (a plane and its flip are one).
    std::vector<double> cost(static_cast<std::size_t>(steps));
    const Vec3 u0 = t.cross(w0);
    auto normal_at = [&](int k) {
      const double a = kPi * k / steps;
      return Vec3(std::cos(a) * w0 + std::sin(a) * u0);
    };
    // Each plane's score is computed alone (the tree is only read): in parallel. A plane whose
    // score exceeds (1 + near_best) × the lowest cannot be chosen below, so its scoring may
    // stop as soon as it is sure to exceed (1 + near_best) × the lowest complete score so far
    // (never below the final lowest). Which planes stop depends on the threads' timing, but
    // only such planes do: the choice and its score are the same whatever the timing.
    const double tolerance =
        std::max(0.0, near_best);  // a negative one would exclude the lowest itself
    std::mutex lowest_mutex;
    double lowest_so_far = std::numeric_limits<double>::infinity();
    const std::function<double()> bound = [&] {
      const std::lock_guard<std::mutex> lock(lowest_mutex);
      return (1.0 + tolerance) * lowest_so_far;
    };
    detail::parallel_for(cost.size(), threads, [&](std::size_t k) {
      cost[k] = fit(across(normal_at(static_cast<int>(k))), &bound);
      const std::lock_guard<std::mutex> lock(lowest_mutex);
      lowest_so_far = std::min(lowest_so_far, cost[k]);
    });
    // A tube (a tail, a neck; generated figures' heads) fits every plane through its axis
    // about equally, and which one it takes decides only how the map turns it about its axis:
    // of the planes within `near_best` of the best fit, the one least turned from the torso's
    // is taken. A head with a face has one clear minimum.
    const double lowest = *std::min_element(cost.begin(), cost.end());
    const auto turn = [steps](int k) { return std::min(k, steps - k); };  // in steps from w0
    int chosen = -1;
    for (int k = 0; k < steps; ++k)
      if (cost[static_cast<std::size_t>(k)] <= (1.0 + tolerance) * lowest &&
          (chosen < 0 || turn(k) < turn(chosen)))
        chosen = k;
    const double best = cost[static_cast<std::size_t>(chosen)];
    const Vec3 best_w = normal_at(chosen);
    if (!(best < (1.0 - min_gain) * current)) continue;
    ++turned;
    // Nodes beyond the end's vertices take the new plane; those between them and the join
    // blend it with their own, so that the neck does not fold where the two meet.
    for (int n = 0; n < nn; ++n) {
      if (!centre(n) || !beyond(n, 0.0) || node_normal_[n].norm() < 1e-12) continue;
      const double depth = std::abs(node_backbone_s_[n] - s_join);
      const double f = margin > 0 ? std::min(1.0, depth / margin) : 1.0;
      const double sign =
          node_normal_[n].dot(best_w) < 0 ? -1.0 : 1.0;  // the same plane, oriented as best_w
      node_normal_[n] = ((1 - f) * sign * node_normal_[n] + f * best_w).normalized();
      node_offset_[n] =
          (1 - f) * sign * node_offset_[n];  // the new plane passes through the skeleton
    }
  }
  return turned;
}

void SkeletonMirror::refine_centre_planes(const MatX3d& V, const std::vector<int>& vertex_bone,
                                          int bins, int rounds, double max_turn_deg,
                                          double root_fraction, int max_bin_vertices, int threads,
                                          const std::vector<char>* needed_nodes, int spin_steps,
                                          double spin_deg) {
  if (bins < 1 || rounds < 1 || !(backbone_length_ > 0)) return;
  const SkeletonGraph& g = *g_;
  // Centre vertices: their point on the bone, the node there and its backbone bin.
  std::vector<std::vector<PlaneMember>> members(static_cast<std::size_t>(bins));
  std::vector<int> ids;
  for (int v = 0; v < static_cast<int>(V.rows()); ++v) {
    const int b = vertex_bone[static_cast<std::size_t>(v)];
    if (b < 0) continue;
    const Bone& bone = bones_->bones[static_cast<std::size_t>(b)];
    const int probe = bone_probe_node(bone);
    if (!fits_plane(probe)) continue;
    const BonePoint bp = closest_on_bone(g, bone, V.row(v).transpose());
    const int node = bone.nodes[static_cast<std::size_t>(bp.segment)];
    if (node_backbone_s_[node] < 0 || node_normal_[node].norm() < 1e-12) continue;
    const int bin = std::min(bins - 1, static_cast<int>(bins * node_backbone_s_[node] / backbone_length_));
    members[static_cast<std::size_t>(bin)].push_back({v, bp.point, node});
    ids.push_back(v);
  }
  if (ids.size() < 30) return;
  // Every centre vertex stays a possible partner (the tree), but a bin's plane is fitted to
  // evenly spaced members only: a plane needs a few thousand points, not 50k (at 100k
  // vertices the full fit took 0.5–1.5 s, docs/benchmarks.md).
  const detail::PointTree tree(V, ids);
  if (max_bin_vertices > 0)
    for (auto& M : members)
      if (static_cast<int>(M.size()) > max_bin_vertices) {
        std::vector<PlaneMember> kept;
        kept.reserve(static_cast<std::size_t>(max_bin_vertices));
        for (int i = 0; i < max_bin_vertices; ++i)
          kept.push_back(M[static_cast<std::size_t>(static_cast<long>(i) * static_cast<long>(M.size()) / max_bin_vertices)]);
        M = std::move(kept);
      }

  // Per bin: `fit_mirror_plane`, started from the planes in `normals`.
  struct BinFit {
    Vec3 normal = Vec3::Zero();
    double offset = 0, cost = 0;
    bool valid = false;
  };
  // A bin's starting plane (zero when the bin cannot be fitted) and its members' mean arc
  // position: both known before any fit.
  auto start_of = [&](const std::vector<Vec3>& normals, int k, double* s_mean) {
    const auto& M = members[static_cast<std::size_t>(k)];
    if (M.size() < 30) return Vec3(Vec3::Zero());
    Vec3 w = Vec3::Zero();
    double s_sum = 0;
    for (const PlaneMember& m : M) {
      const Vec3 n = normals[m.node];
      w += n.dot(normals[M.front().node]) < 0 ? -n : n;
      s_sum += node_backbone_s_[m.node];
    }
    if (s_mean) *s_mean = s_sum / static_cast<double>(M.size());
    return w.norm() < 1e-12 ? Vec3(Vec3::Zero()) : Vec3(w.normalized());
  };
  auto fit_bin = [&](const std::vector<Vec3>& normals, int k) {
    BinFit fit;
    const Vec3 w = start_of(normals, k, nullptr);
    if (w.norm() == 0.0) return fit;
    const PlaneFit icp = fit_mirror_plane(V, members[static_cast<std::size_t>(k)], tree, w, 0.0,
                                          rounds, max_turn_deg);
    fit.normal = icp.normal, fit.offset = icp.offset, fit.cost = icp.cost, fit.valid = true;
    return fit;
  };
  // Two starting planes, the better fit per bin kept: the limbs' skeleton directions (right
  // for a twisted spine, TOSCA cat1) and their roots' surface (right for a posed quadruped,
  // dog0, wolf0; see planes_from_limb_roots).
  const std::vector<Vec3> skeleton_normals = node_normal_;
  std::vector<Vec3> root_normals;
  if (root_fraction > 0) {
    planes_from_limb_roots(V, vertex_bone, root_fraction);
    root_normals = node_normal_;
    node_normal_ = skeleton_normals;
  }
  // Every (start, bin) fit is independent (each writes its own; the tree is only read): one
  // loop over all of them keeps both threads busy where bins differ in size.
  const std::size_t nb = static_cast<std::size_t>(bins), starts = root_fraction > 0 ? 2 : 1;
  // Where each bin lies and whether either start can fit it are known before any fit, and so
  // are the two bins each node's plane is interpolated from.
  std::vector<double> bin_s(nb, 0.0);
  std::vector<int> good;
  for (std::size_t k = 0; k < nb; ++k) {
    const bool a = start_of(skeleton_normals, static_cast<int>(k), &bin_s[k]).norm() > 0;
    const bool b = starts == 2 && start_of(root_normals, static_cast<int>(k), nullptr).norm() > 0;
    if (a || b) good.push_back(static_cast<int>(k));
  }
  if (good.empty()) return;
  // Positions in `good` of the bins around arc position sv (the same one twice beyond the ends).
  auto bracket = [&](double sv) -> std::pair<std::size_t, std::size_t> {
    if (sv <= bin_s[good.front()]) return {0, 0};
    if (sv >= bin_s[good.back()]) return {good.size() - 1, good.size() - 1};
    std::size_t a = 0;
    while (bin_s[good[a + 1]] < sv) ++a;
    return {a, a + 1};
  };
  auto has_plane = [&](int v) {
    return node_backbone_s_[v] >= 0 && node_normal_[v].norm() >= 1e-12;
  };
  std::vector<char> fit_wanted(nb, needed_nodes ? 0 : 1);
  if (needed_nodes)
    for (int v = 0; v < g.num_nodes(); ++v)
      if ((*needed_nodes)[static_cast<std::size_t>(v)] && has_plane(v)) {
        const auto [a, b] = bracket(node_backbone_s_[v]);
        fit_wanted[static_cast<std::size_t>(good[a])] =
            fit_wanted[static_cast<std::size_t>(good[b])] = 1;
      }
  std::vector<BinFit> all(starts * nb);
  detail::parallel_for(all.size(), threads, [&](std::size_t t) {
    if (fit_wanted[t % nb])
      all[t] = fit_bin(t < nb ? skeleton_normals : root_normals, static_cast<int>(t % nb));
  });
  std::vector<BinFit> fits(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(nb));
  for (std::size_t k = 0; starts == 2 && k < nb; ++k)
    if (all[nb + k].valid && (!fits[k].valid || all[nb + k].cost < fits[k].cost))
      fits[k] = all[nb + k];
  // The rounds settle in the nearest minimum. TOSCA victoria1's pelvis is turned against her
  // chest, and from the limbs' planes its bins ended 14-15° from the ground truth's plane at
  // twice the trimmed residual (162 against 81). So each bin starts once more from its plane
  // turned about the backbone's axis, by the turn (of ±k · spin_deg) whose plane fits best
  // as it stands, and keeps what the rounds reach from there when that fits better. The
  // rounds run whatever the start's own residual: it was higher than the settled one on every
  // bin measured, and lower after the rounds on victoria1's last two.
  if (spin_steps > 0 && spin_deg > 0)
    detail::parallel_for(nb, threads, [&](std::size_t k) {
      if (!fits[k].valid || !fit_wanted[k]) return;
      const std::vector<PlaneMember>& M = members[k];
      const Vec3 w = fits[k].normal;
      Vec3 axis = Vec3::Zero();  // the backbone's direction over the bin, off the normal
      for (const PlaneMember& m : M) {
        const Vec3& t = node_tangent_[m.node];
        axis += t.dot(axis) < 0 ? Vec3(-t) : t;
      }
      axis -= axis.dot(w) * w;
      if (axis.norm() < 1e-9) return;
      axis.normalize();
      double start_cost = std::numeric_limits<double>::infinity();
      Vec3 start = w;
      for (int j = -spin_steps; j <= spin_steps; ++j) {
        if (j == 0) continue;
        const Vec3 n = Eigen::AngleAxisd(j * spin_deg * kPi / 180.0, axis) * w;
        const double cost = fit_mirror_plane(V, M, tree, n, 0.0, 1, 180.0).cost;  // as it stands
        if (cost < start_cost) start_cost = cost, start = n;
      }
      const PlaneFit spun = fit_mirror_plane(V, M, tree, start, 0.0, rounds, max_turn_deg);
      if (spun.cost < fits[k].cost)
        fits[k].normal = spun.normal, fits[k].offset = spun.offset, fits[k].cost = spun.cost;
    });
  std::vector<Vec3> bin_normal(nb, Vec3::Zero());
  std::vector<double> bin_offset(nb, 0.0);
  for (std::size_t k = 0; k < nb; ++k)
    bin_normal[k] = fits[k].normal, bin_offset[k] = fits[k].offset;
  // Consistent signs from bin to bin (within each run of fitted bins: a node's plane comes
  // from two neighbouring bins, and its reflection does not depend on the common sign).
  for (std::size_t a = 1; a < good.size(); ++a)
    if (fit_wanted[good[a]] && fit_wanted[good[a - 1]] &&
        bin_normal[good[a]].dot(bin_normal[good[a - 1]]) < 0)
      bin_normal[good[a]] = -bin_normal[good[a]], bin_offset[good[a]] = -bin_offset[good[a]];
  // Nodes take the refined plane of the bins around them, linear in backbone arc length.
  for (int v = 0; v < g.num_nodes(); ++v) {
    if (!has_plane(v)) continue;
    const double sv = node_backbone_s_[v];
    const auto [ia, ib] = bracket(sv);
    const int ka = good[ia], kb = good[ib];
    if (!fit_wanted[static_cast<std::size_t>(ka)] || !fit_wanted[static_cast<std::size_t>(kb)])
      continue;
    Vec3 w;
    double offset;
    if (ka == kb) {
      w = bin_normal[ka], offset = bin_offset[ka];
    } else {
      const double span = bin_s[kb] - bin_s[ka];
      const double f = span > 0 ? (sv - bin_s[ka]) / span : 0.5;
      w = ((1 - f) * bin_normal[ka] + f * bin_normal[kb]).normalized();
      offset = (1 - f) * bin_offset[ka] + f * bin_offset[kb];
    }
    // The reflection does not depend on the normal's sign; the offset is along it.
    node_normal_[v] = w;
    node_offset_[v] = offset;
  }
}

}  // namespace skelsym
