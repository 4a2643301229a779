#include "skelsym/backbone/affinity.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <Eigen/Eigenvalues>

#include "skelsym/core/exceptions.h"

namespace skelsym {
namespace {

double gauss(double r, double h) { return std::exp(-2.0 * r * r / (h * h)); }

double relative_difference(double a, double b) {
  const double s = a + b;
  return s > 0.0 ? std::abs(a - b) / s : 0.0;
}

// 2D only (A.1.b): which side of P the branch from P towards end node `e` leaves on, by the
// sign of the 2D cross product of P's local tangent and the branch's first segment.
int side_of_path(const SkeletonGraph& g, const HangingSubtrees& split,
                 const std::vector<std::vector<int>>& adj, int e) {
  const int p = split.joining_node[static_cast<std::size_t>(e)];
  const int k = split.path_position[static_cast<std::size_t>(p)];
  const auto& path = split.path;
  const int prev = path[static_cast<std::size_t>(std::max(0, k - 1))];
  const int next = path[static_cast<std::size_t>(std::min<int>(static_cast<int>(path.size()) - 1, k + 1))];
  const Eigen::Vector2d t = (g.positions.row(next) - g.positions.row(prev)).head<2>().transpose();
  const int sub = split.subtree[static_cast<std::size_t>(e)];
  for (const int q : adj[static_cast<std::size_t>(p)]) {
    if (split.subtree[static_cast<std::size_t>(q)] != sub) continue;
    const Eigen::Vector2d v = (g.positions.row(q) - g.positions.row(p)).head<2>().transpose();
    const double c = t.x() * v.y() - t.y() * v.x();
    return c > 0.0 ? 1 : (c < 0.0 ? -1 : 0);
  }
  return 0;
}

// The taper profile of end node i's branch from its joining node j on P: mean skeleton radius
// per arc-length bin from j to the tip, over the mean of the outer half. Empty when the skeleton
// has no radii or the branch has no length.
std::vector<double> taper_profile(const EndNodeContext& ctx, int i, int j, int bins) {
  const SkeletonGraph& g = *ctx.skeleton;
  if (g.radius.size() != g.num_nodes() || bins < 2) return {};
  // ctx.end_node_parent[i] is the shortest-path tree rooted at end node i, so walking parents
  // from j reaches the tip along the branch.
  const std::vector<int>& parent = ctx.end_node_parent[static_cast<std::size_t>(i)];
  const int tip = ctx.end_nodes[static_cast<std::size_t>(i)];
  std::vector<double> s, r;
  double arc = 0.0;
  for (int u = j;; u = parent[static_cast<std::size_t>(u)]) {
    s.push_back(arc);
    r.push_back(g.radius(u));
    if (u == tip || parent[static_cast<std::size_t>(u)] < 0) break;
    arc += edge_length(g, u, parent[static_cast<std::size_t>(u)]);
  }
  if (!(arc > 0.0)) return {};
  std::vector<double> sum(static_cast<std::size_t>(bins), 0.0), count(static_cast<std::size_t>(bins), 0.0);
  for (std::size_t k = 0; k < s.size(); ++k) {
    const int b = std::min(bins - 1, static_cast<int>(bins * s[k] / arc));
    sum[static_cast<std::size_t>(b)] += r[k];
    count[static_cast<std::size_t>(b)] += 1.0;
  }
  std::vector<double> profile(static_cast<std::size_t>(bins));
  for (int b = 0; b < bins; ++b) {
    if (count[static_cast<std::size_t>(b)] > 0.0) {
      profile[static_cast<std::size_t>(b)] = sum[static_cast<std::size_t>(b)] / count[static_cast<std::size_t>(b)];
      continue;
    }
    // A bin no node falls in (a long edge): the radius interpolated at its centre.
    const double at = (b + 0.5) * arc / bins;
    std::size_t k = 1;
    while (k + 1 < s.size() && s[k] < at) ++k;
    const double t = s[k] > s[k - 1] ? std::clamp((at - s[k - 1]) / (s[k] - s[k - 1]), 0.0, 1.0) : 0.0;
    profile[static_cast<std::size_t>(b)] = r[k - 1] + t * (r[k] - r[k - 1]);
  }
  double outer = 0.0;
  for (int b = bins / 2; b < bins; ++b) outer += profile[static_cast<std::size_t>(b)];
  outer /= bins - bins / 2;
  if (!(outer > 0.0)) return {};
  for (double& v : profile) v /= outer;
  return profile;
}

double profile_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) d += relative_difference(a[k], b[k]);
  return d / static_cast<double>(a.size());
}

// Planar star junctions (AffinityOptions::star_min_branches): junctions joined by key-graph
// branches shorter than the larger of their radii are one cluster; its leaving branches are
// ordered by angle about the normal of the plane their directions span.
std::vector<StarJunction> find_stars(const EndNodeContext& ctx, const AffinityOptions& options) {
  const SkeletonGraph& g = *ctx.skeleton;
  const KeyGraph& kg = ctx.key;
  const int N = g.num_nodes();
  const bool has_radius = g.radius.size() == N;
  // Without radii (a skeleton read from a file may have none), a unit-cube 0.03 stands in.
  auto radius = [&](int v) { return has_radius && g.radius[v] > 0.0 ? g.radius[v] : 0.03 / ctx.scale; };
  std::vector<int> root(static_cast<std::size_t>(N));
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](int v) {
    while (root[static_cast<std::size_t>(v)] != v) v = root[static_cast<std::size_t>(v)] = root[static_cast<std::size_t>(root[static_cast<std::size_t>(v)])];
    return v;
  };
  auto is_junction = [&](int v) { return kg.degree[static_cast<std::size_t>(v)] >= 3; };
  std::vector<char> short_branch(kg.branches.size(), 0);
  for (std::size_t b = 0; b < kg.branches.size(); ++b) {
    const Branch& br = kg.branches[b];
    if (br.from == br.to || !is_junction(br.from) || !is_junction(br.to)) continue;
    if (br.length < std::max(radius(br.from), radius(br.to))) {
      short_branch[b] = 1;
      root[static_cast<std::size_t>(find(br.from))] = find(br.to);
    }
  }
  std::vector<StarJunction> stars;
  for (int c = 0; c < N; ++c) {
    if (!is_junction(c) || find(c) != c) continue;
    StarJunction star;
    for (int v = 0; v < N; ++v)
      if (is_junction(v) && find(v) == c) star.nodes.push_back(v);
    for (std::size_t b = 0; b < kg.branches.size(); ++b)
      if (short_branch[b] && find(kg.branches[b].from) == c)
        star.nodes.insert(star.nodes.end(), kg.branches[b].nodes.begin() + 1, kg.branches[b].nodes.end() - 1);
    std::sort(star.nodes.begin(), star.nodes.end());
    auto in = [&star](int v) { return std::binary_search(star.nodes.begin(), star.nodes.end(), v); };
    Vec3 centre = Vec3::Zero();
    double r = 0.0;
    for (const int v : star.nodes)
      if (is_junction(v)) {
        centre += g.positions.row(v).transpose();
        r = std::max(r, radius(v));
      }
    centre /= static_cast<double>(std::count_if(star.nodes.begin(), star.nodes.end(), is_junction));
    // Leaving branches, walked from the cluster outwards.
    std::vector<std::vector<int>> walks;
    for (std::size_t b = 0; b < kg.branches.size(); ++b) {
      if (short_branch[b]) continue;
      const Branch& br = kg.branches[b];
      if (in(br.from)) walks.push_back(br.nodes);
      if (in(br.to)) walks.emplace_back(br.nodes.rbegin(), br.nodes.rend());
    }
    if (static_cast<int>(walks.size()) >= options.star_min_branches) {
      std::vector<Vec3> dir;
      for (const auto& w : walks) {
        Vec3 q = g.positions.row(w.back()).transpose();
        for (std::size_t k = 1; k < w.size(); ++k)
          if ((g.positions.row(w[k]).transpose() - centre).norm() > options.star_exit_radii * r) {
            q = g.positions.row(w[k]).transpose();
            break;
          }
        const Vec3 d = q - centre;
        dir.push_back(d.norm() > 0.0 ? Vec3(d.normalized()) : Vec3::Zero());
      }
      Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
      for (const Vec3& d : dir) C += d * d.transpose();
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
      if (C.trace() > 0.0 && eig.eigenvalues()(0) < options.star_flatness * C.trace()) {
        const Vec3 e1 = eig.eigenvectors().col(2), e2 = eig.eigenvectors().col(1);
        std::vector<std::pair<double, int>> order;
        for (std::size_t k = 0; k < walks.size(); ++k)
          order.push_back({std::atan2(dir[k].dot(e2), dir[k].dot(e1)), walks[k][1]});
        std::sort(order.begin(), order.end());
        for (const auto& o : order) star.exits.push_back(o.second);
        // Tie groups: runs of exits closer than star_tie_degrees, around the circle.
        const int m = static_cast<int>(order.size());
        const double tie = options.star_tie_degrees * M_PI / 180.0;
        auto gap = [&](int k) {  // from exit k to exit k + 1
          const double d = order[static_cast<std::size_t>((k + 1) % m)].first - order[static_cast<std::size_t>(k)].first;
          return d < 0.0 ? d + 2.0 * M_PI : d;
        };
        int start = 0;  // a run starts after a wide gap (if every gap is narrow, one group)
        while (start < m && !(gap((start + m - 1) % m) >= tie)) ++start;
        star.tie.assign(static_cast<std::size_t>(m), 0);
        if (start < m) {
          int group = 0;
          for (int t = 0; t < m; ++t) {
            const int k = (start + t) % m;
            if (t > 0 && gap((k + m - 1) % m) >= tie) ++group;
            star.tie[static_cast<std::size_t>(k)] = group;
          }
        }
        // The exit each end node lies beyond: walk its shortest-path tree from the cluster.
        for (int i = 0; i < ctx.n(); ++i) {
          const std::vector<int>& parent = ctx.end_node_parent[static_cast<std::size_t>(i)];
          int v = star.nodes.front();
          while (v >= 0 && in(v)) v = parent[static_cast<std::size_t>(v)];
          const auto it = std::find(star.exits.begin(), star.exits.end(), v);
          star.end_exit.push_back(it == star.exits.end() ? -1 : static_cast<int>(it - star.exits.begin()));
        }
        stars.push_back(std::move(star));
      }
    }
  }
  return stars;
}

}  // namespace

EndNodeContext make_end_node_context(const SkeletonGraph& skeleton, const AffinityOptions& options) {
  check_skeleton_graph(skeleton, "skeleton");
  if (!is_connected(skeleton)) throw InvalidInput("backbone detection needs a connected skeleton");
  EndNodeContext ctx;
  ctx.skeleton = &skeleton;
  ctx.key = key_graph(skeleton);
  ctx.end_nodes = ctx.key.end_nodes;
  const int n = ctx.n();
  if (n < 2)
    throw InvalidInput("backbone detection needs at least 2 end nodes; the skeleton has " +
                       std::to_string(n));
  ctx.scale = skeleton.normalization.scale;
  ctx.index_of_node.assign(static_cast<std::size_t>(skeleton.num_nodes()), -1);
  for (int i = 0; i < n; ++i) ctx.index_of_node[static_cast<std::size_t>(ctx.end_nodes[static_cast<std::size_t>(i)])] = i;
  ctx.geodesic = key_node_distances(skeleton, ctx.end_nodes) * ctx.scale;
  for (int i = 0; i < n; ++i)
    ctx.end_node_parent.push_back(geodesic_distances(skeleton, ctx.end_nodes[static_cast<std::size_t>(i)]).parent);
  {
    const auto adj = adjacency_lists(skeleton);
    ctx.adjacency_begin.assign(1, 0);
    for (const auto& a : adj) {
      ctx.adjacency.insert(ctx.adjacency.end(), a.begin(), a.end());
      ctx.adjacency_begin.push_back(static_cast<int>(ctx.adjacency.size()));
    }
  }
  for (const Branch& b : ctx.key.branches) {
    std::vector<double> len;
    for (std::size_t k = 1; k < b.nodes.size(); ++k) len.push_back(edge_length(skeleton, b.nodes[k - 1], b.nodes[k]) * ctx.scale);
    ctx.branch_edge_length.push_back(std::move(len));
  }

  // kNN graph: i ~ j when j is among i's k nearest by geodesic distance, or i among j's.
  const int k = std::min(n - 1, std::max(1, options.knn));
  std::vector<std::vector<char>> adj(static_cast<std::size_t>(n), std::vector<char>(static_cast<std::size_t>(n), 0));
  for (int i = 0; i < n; ++i) {
    std::vector<int> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    order.erase(order.begin() + i);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return ctx.geodesic(i, a) < ctx.geodesic(i, b); });
    for (int r = 0; r < k; ++r) {
      const int j = order[static_cast<std::size_t>(r)];
      adj[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = adj[static_cast<std::size_t>(j)][static_cast<std::size_t>(i)] = 1;
    }
  }
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (adj[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)]) ctx.knn_edges.push_back({i, j});

  ctx.sdf = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
  if (skeleton.sdf.size() == skeleton.num_nodes())
    for (int i = 0; i < n; ++i) ctx.sdf(i) = skeleton.sdf(ctx.end_nodes[static_cast<std::size_t>(i)]) * ctx.scale;
  double sum = 0.0;
  int count = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (std::isfinite(ctx.sdf(i)) && std::isfinite(ctx.sdf(j))) sum += std::abs(ctx.sdf(i) - ctx.sdf(j)), ++count;
  ctx.gamma = count > 0 ? sum / count : 0.0;
  if (options.star_min_branches > 0) ctx.stars = find_stars(ctx, options);
  return ctx;
}

NodeAffinity node_affinity(const EndNodeContext& ctx, const std::vector<int>& path,
                           const AffinityOptions& options, int star_variant) {
  const SkeletonGraph& g = *ctx.skeleton;
  const int n = ctx.n();
  NodeAffinity out;
  out.split = hanging_subtrees(g, path);
  out.K = Eigen::MatrixXd::Zero(n, n);
  out.on_path.assign(static_cast<std::size_t>(n), 0);
  const double sigma_s = options.sigma_s > 0.0 ? options.sigma_s : ctx.gamma;
  const bool use_sdf = sigma_s > 0.0;

  std::vector<int> side;
  if (g.dimension == 2) {
    const auto adj = adjacency_lists(g);
    side.assign(static_cast<std::size_t>(n), 0);
    for (int i = 0; i < n; ++i) {
      const int e = ctx.end_nodes[static_cast<std::size_t>(i)];
      if (out.split.path_position[static_cast<std::size_t>(e)] < 0) side[static_cast<std::size_t>(i)] = side_of_path(g, out.split, adj, e);
    }
  }

  // Stars P runs through: the exits of P's two branches there (star_min_branches).
  struct StarOnPath { const StarJunction* star; int p, q, fixed; };
  std::vector<StarOnPath> stars;
  for (const StarJunction& star : ctx.stars) {
    auto in = [&](int v) { return std::binary_search(star.nodes.begin(), star.nodes.end(), v); };
    auto exit_index = [&](int v) {
      const auto it = std::find(star.exits.begin(), star.exits.end(), v);
      return it == star.exits.end() ? -1 : static_cast<int>(it - star.exits.begin());
    };
    int p = -1, q = -1;
    for (std::size_t k = 0; k + 1 < path.size(); ++k) {
      if (!in(path[k]) && in(path[k + 1])) p = exit_index(path[k]);
      if (in(path[k]) && !in(path[k + 1])) q = exit_index(path[k + 1]);
    }
    if (p < 0 || q < 0) continue;
    // When p and q face each other (q = p + m/2, up to ties) one reflection fixes both.
    const int m = static_cast<int>(star.exits.size());
    bool facing = false;
    for (int x = 0; x < m; ++x)
      if (x != p && star.tie[static_cast<std::size_t>(x)] == star.tie[static_cast<std::size_t>(q)] && (2 * p) % m == (2 * x) % m) facing = true;
    if (facing || out.star_variants >= 8) {
      stars.push_back({&star, p, q, p});
    } else {
      stars.push_back({&star, p, q, (star_variant & out.star_variants) ? q : p});
      out.star_variants *= 2;
    }
  }
  // Exits a and b (not P's) are mirror images about the fixed exit f when a + b ≡ 2f (mod m),
  // with each exit free to take any position of its tie group; two exits of one group may
  // always match. End nodes beyond P's own exits hang off P elsewhere: not constrained here.
  auto mirror_ordered = [&](int i, int j) {
    for (const StarOnPath& s : stars) {
      const StarJunction& st = *s.star;
      const int a = st.end_exit[static_cast<std::size_t>(i)], b = st.end_exit[static_cast<std::size_t>(j)];
      if (a < 0 || b < 0 || a == s.p || a == s.q || b == s.p || b == s.q) continue;
      const auto& tie = st.tie;
      if (tie[static_cast<std::size_t>(a)] == tie[static_cast<std::size_t>(b)]) continue;
      const int m = static_cast<int>(st.exits.size());
      bool ok = false;
      for (int x = 0; x < m && !ok; ++x) {
        if (tie[static_cast<std::size_t>(x)] != tie[static_cast<std::size_t>(a)]) continue;
        for (int y = 0; y < m && !ok; ++y) {
          if (tie[static_cast<std::size_t>(y)] != tie[static_cast<std::size_t>(b)]) continue;
          for (int z = 0; z < m && !ok; ++z)
            if (tie[static_cast<std::size_t>(z)] == tie[static_cast<std::size_t>(s.fixed)] && (x + y) % m == (2 * z) % m) ok = true;
        }
      }
      if (!ok) return false;
    }
    return true;
  };

  for (int i = 0; i < n; ++i) {
    const int ei = ctx.end_nodes[static_cast<std::size_t>(i)];
    out.on_path[static_cast<std::size_t>(i)] = out.split.path_position[static_cast<std::size_t>(ei)] >= 0;
    out.K(i, i) = out.on_path[static_cast<std::size_t>(i)] ? 1.0 : options.self_affinity;  // A.2
  }
  // Taper profiles of the branches off P, computed when first needed.
  const bool use_profile = options.sigma_r > 0.0;
  std::vector<std::vector<double>> profile(static_cast<std::size_t>(n));
  std::vector<char> has_profile(static_cast<std::size_t>(n), 0);
  auto profile_of = [&](int i) -> const std::vector<double>& {
    if (!has_profile[static_cast<std::size_t>(i)]) {
      const int e = ctx.end_nodes[static_cast<std::size_t>(i)];
      profile[static_cast<std::size_t>(i)] =
          taper_profile(ctx, i, out.split.joining_node[static_cast<std::size_t>(e)], options.profile_bins);
      has_profile[static_cast<std::size_t>(i)] = 1;
    }
    return profile[static_cast<std::size_t>(i)];
  };

  for (int i = 0; i < n; ++i) {
    if (out.on_path[static_cast<std::size_t>(i)]) continue;
    const int ei = ctx.end_nodes[static_cast<std::size_t>(i)];
    for (int j = i + 1; j < n; ++j) {
      if (out.on_path[static_cast<std::size_t>(j)]) continue;
      const int ej = ctx.end_nodes[static_cast<std::size_t>(j)];
      if (out.split.subtree[static_cast<std::size_t>(ei)] == out.split.subtree[static_cast<std::size_t>(ej)]) {
        // A.1.a, unless their paths to P part close to P (a short stem). On a tree the stem is
        // (l_iP + l_jP − l_ij) / 2: the walk from P to where i's and j's paths meet.
        const double li = out.split.distance_to_path[static_cast<std::size_t>(ei)] * ctx.scale;
        const double lj = out.split.distance_to_path[static_cast<std::size_t>(ej)] * ctx.scale;
        const double stem = 0.5 * (li + lj - ctx.geodesic(i, j));
        if (!(stem <= options.max_stem)) continue;
      }
      if (!side.empty() && side[static_cast<std::size_t>(i)] != 0 && side[static_cast<std::size_t>(i)] == side[static_cast<std::size_t>(j)]) continue;  // A.1.b
      if (!stars.empty() && !mirror_ordered(i, j)) continue;
      const double d_b = out.split.along_path_distance(ei, ej) * ctx.scale;
      const double d_l = relative_difference(out.split.distance_to_path[static_cast<std::size_t>(ei)],
                                             out.split.distance_to_path[static_cast<std::size_t>(ej)]);
      if (!(d_b < options.cutoff * options.sigma_b) || !(d_l < options.cutoff * options.sigma_l)) continue;
      double c = gauss(d_b, options.sigma_b) + gauss(d_l, options.sigma_l);
      int terms = 2;
      if (std::isfinite(ctx.sdf(i)) && std::isfinite(ctx.sdf(j))) {
        if (options.max_sdf_relative_difference > 0.0 &&
            !(relative_difference(ctx.sdf(i), ctx.sdf(j)) < options.max_sdf_relative_difference))
          continue;
        if (use_sdf) {
          const double d_s = std::abs(ctx.sdf(i) - ctx.sdf(j));
          if (!(d_s < options.cutoff * sigma_s)) continue;
          c += gauss(d_s, sigma_s);
          ++terms;
        }
      }
      if (use_profile) {
        const std::vector<double>& pi = profile_of(i);
        const std::vector<double>& pj = profile_of(j);
        if (!pi.empty() && pi.size() == pj.size()) {
          const double d_r = profile_difference(pi, pj);
          if (!(d_r < options.cutoff * options.sigma_r)) continue;
          c += gauss(d_r, options.sigma_r);
          ++terms;
        }
      }
      out.K(i, j) = out.K(j, i) = c / terms;
    }
  }
  return out;
}

MatchingProblem matching_problem(const EndNodeContext& ctx, const Eigen::MatrixXd& K,
                                 const AffinityOptions& options) {
  const int n = ctx.n();
  MatchingProblem p;
  p.n = n;
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (K(i, j) > 0.0) t.emplace_back(MatchingProblem::index(n, i, j), MatchingProblem::index(n, i, j), K(i, j));
  const auto& E = ctx.knn_edges;
  const double NE = static_cast<double>(E.size());
  const Eigen::MatrixXd& l = ctx.geodesic;
  // Every ordered pair (i', j') with {i', j'} a kNN edge and both node affinities non-zero, for
  // each kNN edge (i, j): enumerated from the few allowed partners of i and j (K_p is sparse)
  // instead of all edge pairs. Each W cell is produced once, so the order does not matter.
  std::vector<char> is_edge(static_cast<std::size_t>(n) * n, 0);
  for (const auto& e : E)
    is_edge[static_cast<std::size_t>(e[0]) * n + e[1]] = is_edge[static_cast<std::size_t>(e[1]) * n + e[0]] = 1;
  std::vector<std::vector<int>> partners(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (K(i, j) > 0.0) partners[static_cast<std::size_t>(i)].push_back(j);
  for (const auto& e1 : E) {
    const int i = e1[0], j = e1[1];
    for (const int ip : partners[static_cast<std::size_t>(i)])
      for (const int jp : partners[static_cast<std::size_t>(j)]) {
        if (!is_edge[static_cast<std::size_t>(ip) * n + jp]) continue;
        const double D = std::max(relative_difference(l(i, j), l(ip, jp)), relative_difference(l(i, jp), l(ip, j)));
        if (!(D < options.cutoff * options.sigma_d)) continue;
        const double ke = gauss(D, options.sigma_d) / NE;
        const int a = MatchingProblem::index(n, i, ip), b = MatchingProblem::index(n, j, jp);
        t.emplace_back(a, b, 0.5 * ke);
        t.emplace_back(b, a, 0.5 * ke);
      }
  }
  p.W.resize(n * n, n * n);
  p.W.setFromTriplets(t.begin(), t.end());
  return p;
}

}  // namespace skelsym
