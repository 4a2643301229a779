#include "skelsym/backbone/backbone.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Eigenvalues>

#include "skelsym/core/exceptions.h"
#include "skelsym/core/stopwatch.h"
#include "../detail/parallel.h"
#include "skelsym/skeleton/prune.h"
#include "skelsym/skeleton/skeleton_paths.h"

namespace skelsym {

namespace {

// Per end node off P: its direction across P's tangent at its joining node, towards the
// branch one joining-node radius out along it (0.03 unit-cube units without radii), scaled by
// the sine of the branch's angle to the tangent (a branch continuing P's direction has no
// reliable side); zero when unknown.
std::vector<Vec3> root_directions(const EndNodeContext& ctx, const std::vector<int>& path, const HangingSubtrees& hs) {
  const SkeletonGraph& g = *ctx.skeleton;
  const int n = ctx.n();
  std::vector<Vec3> u(static_cast<std::size_t>(n), Vec3::Zero());
  auto pos = [&](int v) -> Vec3 { return g.positions.row(v).transpose(); };
  for (int i = 0; i < n; ++i) {
    const int e = ctx.end_nodes[static_cast<std::size_t>(i)];
    const int join = hs.path_position[e] >= 0 ? -1 : hs.joining_node[e];
    if (join < 0) continue;
    const int k = hs.path_position[join];
    const int lo = std::max(0, k - 2), hi = std::min(static_cast<int>(path.size()) - 1, k + 2);
    if (lo == hi) continue;
    const Vec3 t = (pos(path[static_cast<std::size_t>(hi)]) - pos(path[static_cast<std::size_t>(lo)])).normalized();
    // The shortest-path tree rooted at e: parents lead from the joining node out to e.
    const std::vector<int>& parent = ctx.end_node_parent[static_cast<std::size_t>(i)];
    const double reach = g.radius.size() == g.num_nodes() && g.radius[join] > 0 ? g.radius[join] : 0.03 / ctx.scale;
    double walked = 0;
    int v = join;
    while (v != e && parent[static_cast<std::size_t>(v)] >= 0 && walked < reach) {
      walked += (pos(parent[static_cast<std::size_t>(v)]) - pos(v)).norm();
      v = parent[static_cast<std::size_t>(v)];
    }
    const Vec3 r = pos(v) - pos(join);
    if (r.norm() > 1e-12) u[static_cast<std::size_t>(i)] = (r - r.dot(t) * t) / r.norm();
  }
  return u;
}

// A candidate's matching (SIS §4.1) for one mirror-order variant (NodeAffinity::star_variants).
// With sigma_o > 0 its pairs are then held to one mirror plane at their roots
// (BackboneOptions::tie_break_sigma_o): the plane's normal is the principal direction of the
// first matching's left-right root differences; K_p is scaled by each pair's consistency with
// it and the matching solved again.
SelfMatching evaluate_variant(const EndNodeContext& ctx, const std::vector<int>& path, const GraphMatcher& matcher,
                              const BackboneOptions& options, double sigma_o, int variant) {
  NodeAffinity affinity = node_affinity(ctx, path, options.affinity, variant);
  MatchingProblem problem = matching_problem(ctx, affinity.K, options.affinity);
  MatchingResult m = matcher.solve(problem);
  if (sigma_o > 0) {
    const int n = ctx.n();
    const std::vector<Vec3> u = root_directions(ctx, path, affinity.split);
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (int i = 0; i < n; ++i) {
      const int j = m.assignment[static_cast<std::size_t>(i)];
      if (j <= i || j >= n || m.assignment[static_cast<std::size_t>(j)] != i) continue;
      const Vec3 d = u[static_cast<std::size_t>(i)] - u[static_cast<std::size_t>(j)];
      C += affinity.K(i, j) * d * d.transpose();
    }
    if (C.trace() > 1e-12) {
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
      const Vec3 w = eig.eigenvectors().col(2).normalized();
      const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() - 2.0 * w * w.transpose();
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          if (i == j || affinity.K(i, j) <= 0) continue;
          const double e = (u[static_cast<std::size_t>(j)] - R * u[static_cast<std::size_t>(i)]).norm();
          affinity.K(i, j) *= e < options.affinity.cutoff * sigma_o ? std::exp(-e * e / (2 * sigma_o * sigma_o)) : 0.0;
        }
      problem = matching_problem(ctx, affinity.K, options.affinity);
      m = matcher.solve(problem);
    }
  }
  SelfMatching sm = score_matching(ctx, path, affinity, problem, m.assignment, options.score);
  sm.solver = m.solver;
  sm.star_variants = affinity.star_variants;
  return sm;
}

// A candidate's matching: the best of its mirror-order variants.
SelfMatching evaluate(const EndNodeContext& ctx, const std::vector<int>& path, const GraphMatcher& matcher,
                      const BackboneOptions& options, double sigma_o) {
  // One matching per mirror-order variant at the stars P runs through; the best score wins
  // (ties: the first variant).
  SelfMatching best;
  for (int variant = 0;; ++variant) {
    SelfMatching sm = evaluate_variant(ctx, path, matcher, options, sigma_o, variant);
    const int variants = sm.star_variants;
    if (variant == 0 || sm.score > best.score) best = std::move(sm);
    if (variant + 1 >= variants) break;
  }
  return best;
}

}  // namespace

SelfMatching evaluate_backbone(const EndNodeContext& ctx, const std::vector<int>& path,
                               const GraphMatcher& matcher, const BackboneOptions& options) {
  return evaluate(ctx, path, matcher, options, 0.0);
}

BackboneResult detect_backbone(const SkeletonGraph& input, const BackboneOptions& options) {
  Stopwatch total;
  BackboneResult result;
  check_skeleton_graph(input, "skeleton");
  result.skeleton = input;
  SkeletonGraph& g = result.skeleton;
  if (options.contract_inner_branches > 0.0) {
    ContractOptions co;
    // ContractOptions takes a fraction of the skeleton's bounding-box diagonal; ours is in
    // unit-cube units.
    const double diagonal_unit = bounding_box_diagonal(g.positions) * g.normalization.scale;
    co.min_branch_length = diagonal_unit > 0.0 ? options.contract_inner_branches / diagonal_unit : 0.0;
    result.contracted_branches = static_cast<double>(contract_short_inner_branches(g, co).contracted_branches.size());
  }
  const EndNodeContext ctx = make_end_node_context(g, options.affinity);
  result.star_junctions = static_cast<int>(ctx.stars.size());
  const KeyGraph& kg = ctx.key;
  if (kg.num_loops > 0)
    result.warnings.push_back("the skeleton has " + std::to_string(kg.num_loops) +
                              " loop(s); candidates use shortest paths (the method assumes a tree)");
  const std::vector<int>& key = kg.key_nodes;
  const int K = static_cast<int>(key.size());
  result.key_nodes = K;

  MatcherOptions mo = options.matcher;
  const auto matcher = make_matcher(options.solver, mo);
  result.solver = matcher->name();

  // Key-node geodesics (GA distances) and shortest-path trees, computed once; a candidate's path
  // is read off its first key node's tree (the path shortest_path returns) when first needed.
  const Eigen::MatrixXd D = key_node_distances(g, key);
  std::vector<std::vector<int>> key_parent;
  for (int a = 0; a < K; ++a) key_parent.push_back(geodesic_distances(g, key[static_cast<std::size_t>(a)]).parent);
  std::vector<std::vector<int>> paths(static_cast<std::size_t>(K * K));
  auto path_of = [&](int a, int b) -> const std::vector<int>& {
    if (a > b) std::swap(a, b);
    auto& p = paths[static_cast<std::size_t>(a * K + b)];
    if (p.empty()) {
      const std::vector<int>& parent = key_parent[static_cast<std::size_t>(a)];
      for (int v = key[static_cast<std::size_t>(b)]; v != -1; v = parent[static_cast<std::size_t>(v)]) p.push_back(v);
      std::reverse(p.begin(), p.end());
    }
    return p;
  };
  std::vector<SelfMatching> evaluated(static_cast<std::size_t>(K * K));
  result.seconds.prepare = total.seconds();

  Stopwatch clock;
  // A batch of candidates is evaluated by up to `threads` workers taking the next candidate in
  // turn; each writes only its candidate's slots (of `paths`, `evaluated`, `fit`), so the
  // values, and everything the search does with them, do not depend on the thread timing.
  const int threads = detail::resolve_threads(options.threads);
  const PathFitness fitness = [&](const std::vector<std::array<int, 2>>& batch) {
    std::vector<double> fit(batch.size(), 0.0);
    auto score_one = [&](std::size_t k) {
      const int a = std::min(batch[k][0], batch[k][1]), b = std::max(batch[k][0], batch[k][1]);
      SelfMatching m = evaluate_backbone(ctx, path_of(a, b), *matcher, options);
      fit[k] = m.score;
      evaluated[static_cast<std::size_t>(a * K + b)] = std::move(m);
    };
    if (batch.empty()) return fit;
    // The first candidate is scored here alone; workers are started only when the rest of the
    // batch would take longer than starting them costs (on a loaded machine a new thread may
    // wait milliseconds for a core). Only the timing depends on this, never the values; an
    // error is the first failing candidate's, in batch order.
    Stopwatch first;
    score_one(0);
    const double rest = first.seconds() * static_cast<double>(batch.size() - 1);
    detail::parallel_for(batch.size() - 1, rest > 2e-3 ? threads : 1, [&](std::size_t k) { score_one(k + 1); });
    return fit;
  };
  const long long all = static_cast<long long>(K) * (K - 1) / 2;
  const bool exhaustive = options.search == SearchMode::Exhaustive ||
                          (options.search == SearchMode::Auto && all <= genetic_evaluations_bound(options.genetic));
  SearchResult search;
  if (exhaustive) {
    search = exhaustive_search(K, fitness);
    result.search = "exhaustive";
  } else {
    const PathsIntersect intersect = [&](int a1, int b1, int a2, int b2) {
      const auto& p = path_of(a1, b1);
      const auto& q = path_of(a2, b2);
      for (const int x : p)
        if (std::find(q.begin(), q.end(), x) != q.end()) return true;
      return false;
    };
    const OnPath on_path = [&](int a, int b, int c) {
      const auto& p = path_of(a, b);
      return std::find(p.begin(), p.end(), key[static_cast<std::size_t>(c)]) != p.end();
    };
    search = genetic_search(D, fitness, intersect, on_path, options.genetic);
    result.search = "genetic";
  }
  result.seconds.search = clock.seconds();
  result.candidates_evaluated = search.evaluations;

  // Ranked candidates; the winner's matching is the result.
  for (std::size_t r = 0; r < search.ranked.size() && static_cast<int>(result.top.size()) < std::max(1, options.top); ++r) {
    const auto& c = search.ranked[r];
    const SelfMatching& m = evaluated[static_cast<std::size_t>(c.a * K + c.b)];
    result.top.push_back({path_of(c.a, c.b), m.score, m.J, m.penalty, static_cast<int>(m.pairs.size())});
  }
  const auto& best = search.ranked.front();
  // Weak evidence: the candidates within weak_margin of the best, re-ranked by their roots'
  // mirror consistency (tie_break_sigma_o).
  std::size_t winner = 0;
  SelfMatching tie_broken;
  double tie_margin = 0;
  const double within = best.fitness - options.weak_margin * std::max(std::abs(best.fitness), 1e-12);
  if (options.tie_break_sigma_o > 0 && search.ranked.size() > 1 && search.ranked[1].fitness > within) {
    std::vector<std::size_t> close;
    for (std::size_t r = 0; r < search.ranked.size() && search.ranked[r].fitness > within; ++r) close.push_back(r);
    std::vector<SelfMatching> again(close.size());
    detail::parallel_for(close.size(), threads, [&](std::size_t k) {
      const auto& c = search.ranked[close[k]];
      again[k] = evaluate(ctx, path_of(c.a, c.b), *matcher, options, options.tie_break_sigma_o);
    });
    std::vector<std::size_t> order(close.size());
    std::iota(order.begin(), order.end(), 0);
    // Ties keep the first ranking's order.
    std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return again[x].score > again[y].score; });
    winner = close[order[0]];
    tie_broken = again[order[0]];
    if (order.size() > 1)
      tie_margin = (again[order[0]].score - again[order[1]].score) / std::max(std::abs(again[order[0]].score), 1e-12);
    result.tie_broken = true;
  }
  const auto& chosen = search.ranked[winner];
  const SelfMatching& m =
      result.tie_broken ? tie_broken : evaluated[static_cast<std::size_t>(chosen.a * K + chosen.b)];
  result.path = path_of(chosen.a, chosen.b);
  if (!m.solver.empty()) result.solver = m.solver;  // e.g. "exact" when `auto` chose it
  result.score = m.score;
  result.J = m.J;
  result.penalty = m.penalty;
  for (std::size_t k = 0; k < m.pairs.size(); ++k) {
    int a = ctx.end_nodes[static_cast<std::size_t>(m.pairs[k][0])], b = ctx.end_nodes[static_cast<std::size_t>(m.pairs[k][1])];
    if (a > b) std::swap(a, b);
    result.pairs.push_back({a, b, m.pair_affinity[k]});
  }
  for (const int i : m.fixed) result.self_nodes.push_back(ctx.end_nodes[static_cast<std::size_t>(i)]);

  // Confidence (SIS §7: the method cannot work when the evidence is too weak).
  if (search.ranked.size() > 1) {
    const double second = search.ranked[1].fitness;
    result.margin = (best.fitness - second) / std::max(std::abs(best.fitness), 1e-12);
    if (result.margin < options.weak_margin) {
      result.confident = false;
      result.warnings.push_back("the best backbone beats the runner-up by only " +
                                std::to_string(100.0 * result.margin).substr(0, 4) + "% of its score");
      if (result.tie_broken)
        result.warnings.push_back("the candidates within " + std::to_string(100.0 * options.weak_margin).substr(0, 4) +
                                  "% were ranked again by their roots' mirror consistency: the winner was candidate " +
                                  std::to_string(winner + 1) + " of the first ranking, ahead by " +
                                  std::to_string(100.0 * tie_margin).substr(0, 4) + "% (docs/backbone.md)");
    }
  }
  const bool any_strong = std::any_of(result.pairs.begin(), result.pairs.end(),
                                      [&](const EndNodePair& p) { return p.affinity >= options.weak_affinity; });
  if (!any_strong) {
    result.confident = false;
    result.warnings.push_back(result.pairs.empty() ? "no end nodes could be paired"
                                                   : "no pair has a node affinity of at least " +
                                                         std::to_string(options.weak_affinity).substr(0, 4));
  }
  result.seconds.total = total.seconds();
  return result;
}

}  // namespace skelsym
