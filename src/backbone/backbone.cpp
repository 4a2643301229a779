#include "skelsym/backbone/backbone.h"

#include <algorithm>
#include <cmath>

#include "skelsym/core/exceptions.h"
#include "skelsym/core/stopwatch.h"
#include "skelsym/skeleton/prune.h"
#include "skelsym/skeleton/skeleton_paths.h"

namespace skelsym {

SelfMatching evaluate_backbone(const EndNodeContext& ctx, const std::vector<int>& path,
                               const GraphMatcher& matcher, const BackboneOptions& options) {
  const NodeAffinity affinity = node_affinity(ctx, path, options.affinity);
  const MatchingProblem problem = matching_problem(ctx, affinity.K, options.affinity);
  const MatchingResult m = matcher.solve(problem);
  SelfMatching sm = score_matching(ctx, path, affinity, problem, m.assignment, options.score);
  sm.solver = m.solver;
  return sm;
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

  // Key-node geodesics (GA distances) and the candidate paths, computed once.
  const Eigen::MatrixXd D = key_node_distances(g, key);
  std::vector<std::vector<int>> paths(static_cast<std::size_t>(K * K));
  auto path_of = [&](int a, int b) -> const std::vector<int>& {
    if (a > b) std::swap(a, b);
    auto& p = paths[static_cast<std::size_t>(a * K + b)];
    if (p.empty()) p = shortest_path(g, key[static_cast<std::size_t>(a)], key[static_cast<std::size_t>(b)]);
    return p;
  };
  std::vector<SelfMatching> evaluated(static_cast<std::size_t>(K * K));
  result.seconds.prepare = total.seconds();

  Stopwatch clock;
  const PathFitness fitness = [&](int a, int b) {
    SelfMatching m = evaluate_backbone(ctx, path_of(a, b), *matcher, options);
    const double s = m.score;
    evaluated[static_cast<std::size_t>(std::min(a, b) * K + std::max(a, b))] = std::move(m);
    return s;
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
  const SelfMatching& m = evaluated[static_cast<std::size_t>(best.a * K + best.b)];
  result.path = path_of(best.a, best.b);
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
