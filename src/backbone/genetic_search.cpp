#include "skelsym/backbone/genetic_search.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <string>

#include "skelsym/core/exceptions.h"

namespace skelsym {
namespace {

// Uniform [0,1) from the engine's raw bits: std::uniform_real_distribution's output is
// implementation-defined, and the search must give the same result everywhere.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Index drawn with probability proportional to weights (all >= 0, not all 0).
int draw(std::mt19937_64& rng, const std::vector<double>& w) {
  double total = 0.0;
  for (const double x : w) total += x;
  if (!(total > 0.0)) return -1;
  double r = uniform01(rng) * total;
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (r < w[i]) return static_cast<int>(i);
    r -= w[i];
  }
  for (std::size_t i = w.size(); i-- > 0;)
    if (w[i] > 0.0) return static_cast<int>(i);
  return -1;
}

// Memoized fitness with deferred evaluation: request() registers a candidate, flush() evaluates
// all pending ones in one batch. seen() counts pending candidates, so the search draws exactly the
// candidates it would draw with immediate evaluation (fitness values are only read after a
// flush: at the next generation's selection and in the hill climb).
class Evaluator {
 public:
  explicit Evaluator(const PathFitness& f) : f_(f) {}
  PathCandidate request(int a, int b) {
    if (a > b) std::swap(a, b);
    if (!cache_.count({a, b}) && pending_set_.insert({a, b}).second) pending_.push_back({a, b});
    return {a, b, 0.0};
  }
  void flush() {
    if (pending_.empty()) return;
    const std::vector<double> fit = f_(pending_);
    if (fit.size() != pending_.size())
      throw InvalidInput("path fitness returned " + std::to_string(fit.size()) + " values for " +
                         std::to_string(pending_.size()) + " candidates");
    for (std::size_t k = 0; k < pending_.size(); ++k) cache_[{pending_[k][0], pending_[k][1]}] = fit[k];
    pending_.clear();
    pending_set_.clear();
  }
  [[nodiscard]] double fitness(int a, int b) const { return cache_.at(std::minmax(a, b)); }
  void refresh(std::vector<PathCandidate>& pop) const {
    for (auto& c : pop) c.fitness = fitness(c.a, c.b);
  }
  [[nodiscard]] bool seen(int a, int b) const {
    const auto key = std::minmax(a, b);
    return cache_.count(key) > 0 || pending_set_.count(key) > 0;
  }
  [[nodiscard]] SearchResult ranked() const {
    SearchResult r;
    for (const auto& [key, fit] : cache_) r.ranked.push_back({key.first, key.second, fit});
    // Fitness descending; ties by ids so the order is total.
    std::stable_sort(r.ranked.begin(), r.ranked.end(),
                     [](const PathCandidate& x, const PathCandidate& y) { return x.fitness > y.fitness; });
    r.evaluations = static_cast<int>(cache_.size());
    return r;
  }

 private:
  const PathFitness& f_;
  std::map<std::pair<int, int>, double> cache_;
  std::vector<std::array<int, 2>> pending_;
  std::set<std::pair<int, int>> pending_set_;
};

}  // namespace

SearchResult exhaustive_search(int num_key_nodes, const PathFitness& fitness) {
  Evaluator eval(fitness);
  for (int a = 0; a < num_key_nodes; ++a)
    for (int b = a + 1; b < num_key_nodes; ++b) eval.request(a, b);
  eval.flush();
  return eval.ranked();
}

int genetic_evaluations_bound(const GeneticOptions& options) {
  const int keep = std::max(1, static_cast<int>(std::lround(options.survivors * options.population)));
  return options.population + options.generations * (options.population - keep);
}

SearchResult genetic_search(const Eigen::MatrixXd& distance, const PathFitness& fitness,
                            const PathsIntersect& intersect, const OnPath& on_path,
                            const GeneticOptions& options) {
  const int K = static_cast<int>(distance.rows());
  if (K < 2) throw InvalidInput("genetic search needs at least 2 key nodes");
  std::mt19937_64 rng(options.seed);
  Evaluator eval(fitness);
  auto by_fitness = [](const PathCandidate& x, const PathCandidate& y) {
    if (x.fitness != y.fitness) return x.fitness > y.fitness;
    return std::make_pair(x.a, x.b) < std::make_pair(y.a, y.b);
  };
  auto contains = [](const std::vector<PathCandidate>& pop, int a, int b) {
    if (a > b) std::swap(a, b);
    return std::any_of(pop.begin(), pop.end(), [&](const PathCandidate& c) { return c.a == a && c.b == b; });
  };

  // A random path: the second end drawn with probability growing with its distance from the
  // first, to favour long paths (§4.2). Returns false when it drew a known candidate.
  auto random_path = [&](std::vector<PathCandidate>& into, bool novel_only) {
    const int a = static_cast<int>(uniform01(rng) * K);
    std::vector<double> w(static_cast<std::size_t>(K));
    for (int c = 0; c < K; ++c) w[static_cast<std::size_t>(c)] = c == a ? 0.0 : distance(a, c);
    const int b = draw(rng, w);
    if (b < 0 || contains(into, a, b) || (novel_only && eval.seen(a, b))) return false;
    into.push_back(eval.request(a, b));
    return true;
  };
  std::vector<PathCandidate> pop;
  const int s = std::max(2, options.population);
  for (int tries = 0; static_cast<int>(pop.size()) < s && tries < 50 * s; ++tries) random_path(pop, false);
  eval.flush();
  eval.refresh(pop);

  const int keep = std::max(1, static_cast<int>(std::lround(options.survivors * s)));
  SearchResult result;
  for (int gen = 0; gen < options.generations; ++gen) {
    std::sort(pop.begin(), pop.end(), by_fitness);
    pop.resize(std::min<std::size_t>(pop.size(), static_cast<std::size_t>(keep)));
    const std::vector<PathCandidate> parents = pop;
    for (int tries = 0; static_cast<int>(pop.size()) < s && tries < 50 * s; ++tries) {
      // Deviation from §4.2: when crossover and mutation keep producing known paths (the
      // population has converged), a random immigrant is added instead, so that each
      // generation still explores. Measured effect in docs/backbone.md.
      if (tries >= 10 * s && tries < 40 * s) {
        random_path(pop, true);
        continue;
      }
      const PathCandidate& p = parents[static_cast<std::size_t>(uniform01(rng) * parents.size())];
      if (uniform01(rng) < options.crossover_rate && parents.size() > 1) {
        // Crossover: swap the ends of two intersecting paths (Fig. 3).
        const PathCandidate& q = parents[static_cast<std::size_t>(uniform01(rng) * parents.size())];
        if (&p == &q || !intersect(p.a, p.b, q.a, q.b)) continue;
        const bool swap_first = uniform01(rng) < 0.5;
        const int c1a = p.a, c1b = swap_first ? q.a : q.b;
        const int c2a = swap_first ? p.b : q.a, c2b = swap_first ? q.b : p.b;
        for (const auto& [x, y] : {std::make_pair(c1a, c1b), std::make_pair(c2a, c2b)})
          if (x != y && !contains(pop, x, y) && (!eval.seen(x, y) || tries > 40 * s) &&
              static_cast<int>(pop.size()) < s)
            pop.push_back(eval.request(x, y));
      } else {
        // Mutation: replace one end by a key node off the path, nearer ones likelier.
        const bool first = uniform01(rng) < 0.5;
        const int moved = first ? p.a : p.b, kept = first ? p.b : p.a;
        std::vector<double> w(static_cast<std::size_t>(K), 0.0);
        double scale = 0.0;
        for (int c = 0; c < K; ++c) scale = std::max(scale, distance(moved, c));
        for (int c = 0; c < K; ++c)
          if (c != kept && c != moved && !on_path(p.a, p.b, c))
            w[static_cast<std::size_t>(c)] = std::exp(-3.0 * distance(moved, c) / std::max(scale, 1e-12));
        const int c = draw(rng, w);
        // Offspring already evaluated add nothing: redraw while tries remain, so that every
        // generation explores new paths (the population otherwise collapses onto its elite).
        if (c < 0 || contains(pop, kept, c) || (eval.seen(kept, c) && tries <= 40 * s)) continue;
        pop.push_back(eval.request(kept, c));
      }
    }
    eval.flush();
    eval.refresh(pop);
    result.generations = gen + 1;
  }
  if (options.polish) {
    // Best-improvement hill climb on the ends of the fittest path found.
    PathCandidate best = eval.ranked().ranked.front();
    for (bool improved = true; improved;) {
      improved = false;
      PathCandidate step = best;
      for (int end = 0; end < 2; ++end)
        for (int c = 0; c < K; ++c) {
          const int kept = end == 0 ? best.b : best.a;
          if (c != kept) eval.request(kept, c);
        }
      eval.flush();
      for (int end = 0; end < 2; ++end)
        for (int c = 0; c < K; ++c) {
          const int kept = end == 0 ? best.b : best.a;
          if (c == kept) continue;
          const auto [lo, hi] = std::minmax(kept, c);
          const PathCandidate cand{lo, hi, eval.fitness(lo, hi)};
          if (cand.fitness > step.fitness) step = cand;
        }
      if (step.fitness > best.fitness) best = step, improved = true;
    }
  }
  SearchResult r = eval.ranked();
  r.generations = result.generations;
  return r;
}

}  // namespace skelsym
