#pragma once
/// \file
/// Backbone detection (SIS §4): P* = argmax_P S(M|P) over paths between key nodes, and the
/// reflective end-node self-matching M|P* that goes with it.

#include <string>
#include <vector>

#include "skelsym/backbone/affinity.h"
#include "skelsym/backbone/genetic_search.h"
#include "skelsym/backbone/matching_score.h"
#include "skelsym/matching/graph_matching.h"
#include "skelsym/skeleton/skeleton_graph.h"

namespace skelsym {

/// How candidates are searched.
enum class SearchMode {
  Auto,        ///< exhaustive when C(K,2) is no more than the genetic search's evaluations
  Genetic,     ///< SIS §4.2
  Exhaustive,  ///< all C(K,2) key-node paths
};

/// Every parameter of backbone detection.
struct BackboneOptions {
  AffinityOptions affinity;
  ScoreOptions score;
  GeneticOptions genetic;
  SearchMode search = SearchMode::Auto;
  MatcherKind solver = MatcherKind::Auto;
  MatcherOptions matcher;
  /// Junction-to-junction branches shorter than this (unit-cube units) are contracted to a point
  /// before matching, so that left/right limbs joining the spine a little apart hang from one
  /// junction. 0 = off (the paper).
  double contract_inner_branches = 0.0;
  int top = 5;                     ///< candidates kept in the result, best first
  /// Threads evaluating candidates (0 = std::thread::hardware_concurrency()). The result does
  /// not depend on it: candidates are drawn in batches and each one's score is computed alone.
  int threads = 0;
  /// Confidence: the detection is flagged when the best score beats the runner-up (another
  /// path) by less than this fraction of |best|, or when no pair has K_p ≥ weak_affinity.
  double weak_margin = 0.05;
  double weak_affinity = 0.3;
  /// Deviation (0 = off, the paper): when the detection is weak by `weak_margin`, the
  /// candidates within that margin of the best are ranked again with their pairs held to one
  /// mirror plane at their roots, with tolerance σ_o: each end node's direction across P where
  /// its branch leaves P (one joining-node radius out) must be the mirror image of its
  /// partner's across the plane that the candidate's first matching spans (K_p × g(e, σ_o),
  /// e = |u_j − R u_i|, cut off at 2σ_o; matching solved again). Only a tie-break: on
  /// skeletons this direction is noisy (true pairs of the CGAL bear and the cheburashka have
  /// e up to 0.9), so it would cost confident detections their pairs (docs/backbone.md).
  double tie_break_sigma_o = 0.0;

  /// The paper's reading, exactly (SIS §4 and §6 defaults; NOTES.md): the struct's defaults.
  static BackboneOptions paper() { return {}; }

  /// The measured improvements over the paper (docs/backbone.md gives each one's effect):
  /// σ_b = 0.06, limbs of one sub-tree matchable through a stem up to 0.12, the branch
  /// taper-profile term with σ_r = 0.1, and no match between end nodes whose SDF differ by a
  /// relative 0.2 or more, mirror order at planar stars of 5 or more branches, and weak
  /// detections re-ranked by the roots' mirror consistency
  /// (σ_o = 0.3; inner-branch contraction measured to hurt, so off). What the tools use by
  /// default.
  static BackboneOptions recommended() {
    BackboneOptions o;
    o.affinity.sigma_b = 0.06;
    o.affinity.max_stem = 0.12;
    o.affinity.sigma_r = 0.1;
    o.affinity.max_sdf_relative_difference = 0.2;
    o.affinity.star_min_branches = 5;
    o.tie_break_sigma_o = 0.3;
    return o;
  }
};

/// One evaluated candidate.
struct BackboneCandidate {
  std::vector<int> path;  ///< skeleton node ids (of BackboneResult::skeleton), end to end
  double score = 0.0;     ///< S = J − c_p
  double J = 0.0;
  double penalty = 0.0;
  int pairs = 0;
};

/// A matched pair of end nodes.
struct EndNodePair {
  int a_node = -1, b_node = -1;  ///< skeleton node ids, a < b
  double affinity = 0.0;         ///< K_p(a, b)
};

/// The backbone and its self-matching.
struct BackboneResult {
  SkeletonGraph skeleton;            ///< the skeleton matched (after contraction); ids refer to it
  std::vector<int> path;             ///< the backbone P*, skeleton node ids
  std::vector<EndNodePair> pairs;    ///< end nodes matched across P*
  std::vector<int> self_nodes;       ///< end nodes on P* or matched to themselves
  double score = 0.0, J = 0.0, penalty = 0.0;
  int candidates_evaluated = 0;
  int key_nodes = 0;
  std::string solver;                ///< the graph-matching solver used
  std::string search;                ///< "exhaustive" or "genetic"
  std::vector<BackboneCandidate> top;  ///< best candidates, best first (top[0] is P*)
  double margin = 0.0;               ///< (best − runner-up) / |best|
  bool confident = true;             ///< false when the evidence is weak (see `warnings`)
  /// The weak detection was decided by the roots' mirror consistency (tie_break_sigma_o):
  /// path, pairs and score are the re-ranked winner's; `top` and `margin` stay the first ranking's.
  bool tie_broken = false;
  std::vector<std::string> warnings;
  double contracted_branches = 0;    ///< inner branches contracted before matching
  int star_junctions = 0;            ///< planar star junctions found (AffinityOptions::star_min_branches)
  struct Seconds {
    double prepare = 0, search = 0, total = 0;
  } seconds;
};

/// Detects the backbone of `skeleton`.
/// \pre skeleton is connected; node positions in input coordinates with a valid normalization
/// \throw InvalidInput if the skeleton is disconnected or has fewer than 2 end nodes.
BackboneResult detect_backbone(const SkeletonGraph& skeleton, const BackboneOptions& options = {});

/// Evaluates one candidate path (skeleton node ids): builds K_p and W, solves, scores.
/// Exposed for tests, stress tests and tools that score a user-given backbone.
SelfMatching evaluate_backbone(const EndNodeContext& ctx, const std::vector<int>& path,
                               const GraphMatcher& matcher, const BackboneOptions& options = {});

}  // namespace skelsym
