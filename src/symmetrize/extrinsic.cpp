#include "skelsym/symmetrize/extrinsic.h"
#include "../detail/rigid_fit.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <deque>
#include <string>

#include "detail/check_inputs.h"
#include "detail/untangle.h"
#include "skelsym/core/exceptions.h"
#include "skelsym/core/normalization.h"
#include "skelsym/core/stopwatch.h"

namespace skelsym {

namespace {

void check_map(const MatX3d& V, const std::vector<int>& m, const char* who) {
  if (static_cast<Eigen::Index>(m.size()) != V.rows())
    throw InvalidInput(std::string(who) + ": the symmetric map has " + std::to_string(m.size()) +
                       " entries for " + std::to_string(V.rows()) + " vertices");
  for (std::size_t i = 0; i < m.size(); ++i)
    if (m[i] < 0 || m[i] >= static_cast<int>(m.size()))
      throw InvalidInput(std::string(who) + ": symmetric map entry " + std::to_string(i) + " is out of range");
}

bool mutual(const std::vector<int>& m, int i) { return m[static_cast<std::size_t>(m[i])] == i; }

// One weighted plane fit: normal = dominant direction of the differences, point = weighted
// mean of the midpoints.
MirrorPlane fit_once(const MatX3d& V, const std::vector<int>& m, const std::vector<double>& w) {
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  Vec3 mid = Vec3::Zero();
  double total = 0.0;
  for (int i = 0; i < static_cast<int>(m.size()); ++i) {
    const int j = m[i];
    if (j <= i || !mutual(m, i) || w[i] <= 0.0) continue;  // each pair once
    const Vec3 d = (V.row(i) - V.row(j)).transpose();
    C += w[i] * d * d.transpose();
    mid += w[i] * 0.5 * (V.row(i) + V.row(j)).transpose();
    total += w[i];
  }
  if (!(total > 0.0) || !(C.trace() > 0.0))
    throw InvalidInput("fit_mirror_plane: no pair of distinct mutually mapped vertices");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
  MirrorPlane p;
  p.normal = eig.eigenvectors().col(2).normalized();
  // A fixed orientation of the normal, so that equal input gives equal output sign.
  Eigen::Index axis = 0;
  p.normal.cwiseAbs().maxCoeff(&axis);
  if (p.normal(axis) < 0) p.normal = -p.normal;
  p.point = mid / total;
  return p;
}

}  // namespace

MirrorPlane fit_mirror_plane(const MatX3d& V, const std::vector<int>& symmetric_map) {
  check_map(V, symmetric_map, "fit_mirror_plane");
  const int n = static_cast<int>(V.rows());
  std::vector<double> w(static_cast<std::size_t>(n), 1.0);
  MirrorPlane p = fit_once(V, symmetric_map, w);
  // Two reweighted rounds: pairs far from mirroring each other (a limb in another pose) count
  // less, so the body, not the limbs, sets the plane.
  for (int round = 0; round < 2; ++round) {
    std::vector<double> e(static_cast<std::size_t>(n), 0.0);
    double sum = 0.0;
    int count = 0;
    for (int i = 0; i < n; ++i) {
      if (!mutual(symmetric_map, i)) continue;
      e[i] = (V.row(i).transpose() - p.reflect(V.row(symmetric_map[i]).transpose())).norm();
      sum += e[i];
      ++count;
    }
    const double mean = count > 0 ? sum / count : 0.0;
    if (!(mean > 0.0)) break;
    for (int i = 0; i < n; ++i) w[i] = 1.0 / (1.0 + (e[i] / mean) * (e[i] / mean));
    p = fit_once(V, symmetric_map, w);
  }
  return p;
}

double mirror_error(const MatX3d& V, const std::vector<int>& symmetric_map, const MirrorPlane& plane) {
  check_map(V, symmetric_map, "mirror_error");
  double sum = 0.0;
  int count = 0;
  for (int i = 0; i < static_cast<int>(symmetric_map.size()); ++i) {
    if (!mutual(symmetric_map, i)) continue;
    sum += (V.row(i).transpose() - plane.reflect(V.row(symmetric_map[i]).transpose())).norm();
    ++count;
  }
  const double diagonal = bounding_box_diagonal(V);
  return count > 0 && diagonal > 0 ? sum / count / diagonal : 0.0;
}

ExtrinsicResult extrinsic_symmetrize(const SurfaceMesh& mesh, const std::vector<int>& symmetric_map,
                                     const SkeletonGraph& skeleton, const BoneSet& bones,
                                     const ExtrinsicOptions& options) {
  Stopwatch clock;
  detail::check_symmetrize_inputs(mesh, skeleton, "extrinsic_symmetrize");
  check_map(mesh.V, symmetric_map, "extrinsic_symmetrize");
  if (bones.bones.empty()) throw InvalidInput("extrinsic_symmetrize: the skeleton has no bones");
  if (options.rounds < 1) throw InvalidInput("extrinsic_symmetrize: rounds must be at least 1");
  if (!(options.turn > 0.0 && options.turn <= 1.0))
    throw InvalidInput("extrinsic_symmetrize: turn must lie in (0, 1]");

  const std::vector<int>& m = symmetric_map;
  const int n = static_cast<int>(mesh.V.rows());
  const int nb = static_cast<int>(bones.bones.size());
  ExtrinsicResult r;
  r.mesh = mesh;
  MatX3d X = mesh.V;
  MatX3d nodes = skeleton.positions;
  r.mirror_error_before = mirror_error(X, m, fit_mirror_plane(X, m));

  // Weights once, on the input pose: skeleton and surface move together, so they stay valid.
  const BoneWeights W = bone_weights(X, mesh.F, skeleton, bones, options.skinning);

  // Bone order: breadth first from the heaviest bone (the body) through shared joint nodes, so
  // that every bone turns about the joint where its parent left it.
  std::vector<int> count(static_cast<std::size_t>(nb), 0);
  for (const int b : W.heaviest)
    if (b >= 0) ++count[static_cast<std::size_t>(b)];
  const int root = static_cast<int>(std::max_element(count.begin(), count.end()) - count.begin());
  std::vector<int> parent(static_cast<std::size_t>(nb), -2), joint(static_cast<std::size_t>(nb), -1), order;
  std::deque<int> queue{root};
  parent[root] = -1;
  while (!queue.empty()) {
    const int b = queue.front();
    queue.pop_front();
    order.push_back(b);
    for (const int end : {bones.bones[b].from, bones.bones[b].to})
      for (const int c : bones.node_bones[static_cast<std::size_t>(end)])
        if (parent[c] == -2) {
          parent[c] = b, joint[c] = end;
          queue.push_back(c);
        }
  }

  std::vector<std::vector<int>> members(static_cast<std::size_t>(nb));
  for (int i = 0; i < n; ++i)
    if (W.heaviest[i] >= 0 && mutual(m, i)) members[W.heaviest[i]].push_back(i);

  const auto vadj = detail::vertex_adjacency(n, mesh.F);
  for (int round = 0; round < options.rounds; ++round) {
    const MirrorPlane plane = fit_mirror_plane(X, m);
    std::vector<BoneTransform> T(static_cast<std::size_t>(nb));  // identity for unreached bones
    for (const int b : order) {
      Eigen::Matrix3d turn = Eigen::Matrix3d::Identity();
      Vec3 p_mean = Vec3::Zero(), q_mean = Vec3::Zero();
      const auto& s = members[b];
      if (static_cast<double>(s.size()) >= options.min_bone_share * n && s.size() >= 3) {
        std::vector<Vec3> P, Q;
        P.reserve(s.size()), Q.reserve(s.size());
        for (const int i : s) {
          P.push_back(X.row(i).transpose());
          Q.push_back(plane.reflect(X.row(m[i]).transpose()));
        }
        Eigen::Quaterniond full(detail::best_rotation(P, Q, p_mean, q_mean));
        if (parent[b] != -1) {
          // Limb bones turn their axis only (swing, no twist): the twist of a near-cylinder
          // about its own axis is set by the map's jitter, and differing twists of
          // neighbouring bones wring the skin between them.
          const Vec3 axis = (nodes.row(bones.bones[b].to) - nodes.row(bones.bones[b].from)).transpose();
          if (axis.norm() > 0) full = Eigen::Quaterniond::FromTwoVectors(axis, full * axis);
        }
        turn = Eigen::Quaterniond::Identity().slerp(options.turn, full).toRotationMatrix();
      }
      else if (parent[b] >= 0)
        turn = T[parent[b]].M;  // too few vertices to tell: turn rigidly with the parent
      BoneTransform& t = T[b];
      t.M = turn;
      if (parent[b] == -1) {  // the body: turns about its centroid and moves towards its mirror
        t.origin = p_mean;
        t.new_origin = p_mean + options.turn * (q_mean - p_mean);
      } else {
        t.origin = nodes.row(joint[b]).transpose();
        t.new_origin = T[parent[b]].apply(t.origin);
      }
    }
    const MatX3d Y = blend(X, W, T);
    // Targets: the mirrored average of each vertex and its partner, exactly plane-symmetric
    // for mutual pairs.
    const MirrorPlane after = fit_mirror_plane(Y, m);
    MatX3d targets(n, 3);
    Eigen::VectorXd weights(n);
    for (int i = 0; i < n; ++i) {
      targets.row(i) = 0.5 * (Y.row(i).transpose() + after.reflect(Y.row(m[i]).transpose())).transpose();
      weights(i) = mutual(m, i) ? 1.0 : 0.0;
    }
    // The nearest-vertex map jitters by about an edge length between neighbours; the
    // displacement towards the targets is smooth apart from that, so it is smoothed first
    // (otherwise the jitter folds faces).
    MatX3d D = targets - Y;
    for (int k = 0; k < options.smoothing_rounds; ++k) {
      const MatX3d before = D;
      for (int i = 0; i < n; ++i) {
        if (vadj[i].empty()) continue;
        Vec3 mean = Vec3::Zero();
        for (const int j : vadj[i]) mean += before.row(j).transpose();
        D.row(i) = 0.5 * before.row(i) + 0.5 * (mean / static_cast<double>(vadj[i].size())).transpose();
      }
    }
    X = laplacian_deform(Y, mesh.F, Y + D, weights, options.laplacian);
    // Faces the straightening turned over (against the skinned pose, which carries the
    // bones' rotations) are smoothed locally.
    r.untangled_faces += detail::untangle(Y, X, mesh.F, vadj, options.untangle_rounds);
    // The skeleton follows its bones (joints with the bone that reached them first).
    for (int v = 0; v < static_cast<int>(nodes.rows()); ++v) {
      const int b = bones.node_bone[static_cast<std::size_t>(v)] >= 0
                        ? bones.node_bone[static_cast<std::size_t>(v)]
                        : (bones.node_bones[static_cast<std::size_t>(v)].empty() ? -1 : bones.node_bones[static_cast<std::size_t>(v)].front());
      if (b >= 0) nodes.row(v) = T[b].apply(nodes.row(v).transpose()).transpose();
    }
    ++r.rounds;
  }
  r.mesh.V = X;
  r.plane = fit_mirror_plane(X, m);
  r.mirror_error_after = mirror_error(X, m, r.plane);
  r.seconds = clock.seconds();
  return r;
}

}  // namespace skelsym
