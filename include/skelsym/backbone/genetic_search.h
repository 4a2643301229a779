#pragma once
/// \file
/// Search over backbone candidates: paths between two key nodes (NOTES.md: #P = C(K,2)).
/// The genetic search of SIS §4.2 and the exhaustive search it approximates.

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

namespace skelsym {

/// A candidate: the path between key nodes `a` < `b` (indices into the caller's key-node list).
struct PathCandidate {
  int a = -1, b = -1;
  double fitness = 0.0;
};

/// Parameters of the genetic search (SIS §4.2 defaults).
struct GeneticOptions {
  int population = 20;       ///< s
  int generations = 20;      ///< g
  double survivors = 0.5;    ///< fraction of the fittest kept each generation (steady state)
  double crossover_rate = 0.5;  ///< share of offspring made by crossover (the rest by mutation)
  std::uint64_t seed = 1;    ///< the search's only source of randomness
  /// Deviation from SIS §4.2 (false = the paper): after the last generation, climb from the best
  /// path by replacing one end with any other key node while that improves the fitness. Costs
  /// at most 2K evaluations per step; measured effect in docs/backbone.md.
  bool polish = true;
};

/// What a search evaluated, fittest first.
struct SearchResult {
  std::vector<PathCandidate> ranked;  ///< every distinct candidate evaluated, fitness descending
  int evaluations = 0;                ///< distinct candidates evaluated (fitness calls)
  int generations = 0;                ///< generations run (0 for exhaustive)
};

/// Fitness of candidate paths: one value per {a, b} (key-node indices, a < b), in order. The
/// searches call it with batches of new candidates (the initial population, each generation's
/// offspring, each hill-climb step, all of exhaustive search), so that the caller may evaluate a
/// batch in parallel; which candidates are asked for never depends on how they are evaluated.
using PathFitness = std::function<std::vector<double>(const std::vector<std::array<int, 2>>& candidates)>;
/// Whether the paths (a1,b1) and (a2,b2) share a skeleton node (crossover needs it).
using PathsIntersect = std::function<bool(int a1, int b1, int a2, int b2)>;
/// Whether key node c lies on the path (a,b) (mutation picks nodes off the path).
using OnPath = std::function<bool(int a, int b, int c)>;

/// Evaluates all C(K,2) candidates.
SearchResult exhaustive_search(int num_key_nodes, const PathFitness& fitness);

/// Steady-state genetic search: s random initial paths (the second end drawn with probability
/// growing with its distance from the first, to favour long paths), then g generations that keep
/// the fittest half and refill with crossover of intersecting paths (ends swapped) and mutation
/// (one end replaced by a key node off the path, nearer ones likelier). Deterministic for a seed.
/// \param distance #K by #K geodesic distances between key nodes
SearchResult genetic_search(const Eigen::MatrixXd& distance, const PathFitness& fitness,
                            const PathsIntersect& intersect, const OnPath& on_path,
                            const GeneticOptions& options = {});

/// The number of distinct fitness evaluations a genetic search makes before polishing.
int genetic_evaluations_bound(const GeneticOptions& options);

}  // namespace skelsym
