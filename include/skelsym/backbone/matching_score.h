#pragma once
/// \file
/// The matching score S(M|P) = J(M) − c_p of SIS Eq. (3): the self-matching's objective minus
/// a penalty on skeleton segments that neither P nor any matched pair's path uses.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skelsym/backbone/affinity.h"

namespace skelsym {

/// Parameters of the unused-segment penalty.
struct ScoreOptions {
  double sigma_p = 0.02;  ///< σ_p (paper: 0.5 σ_b), unit-cube units
  /// Segments are pieces of this length along each branch (NOTES.md: the penalty depends on how
  /// the skeleton is cut; a fixed spacing makes it grow with unused length), unit-cube units.
  double segment_length = 0.01;
};

/// A reflective self-matching of end nodes and its score.
struct SelfMatching {
  std::vector<std::array<int, 2>> pairs;  ///< matched end nodes {i, j}, i < j (end-node indices)
  std::vector<double> pair_affinity;      ///< K_p of each pair
  std::vector<int> fixed;                 ///< end nodes matched to themselves (on P or unpaired)
  double J = 0.0;                         ///< J of the cleaned (involutive) matching
  double penalty = 0.0;                   ///< c_p
  double score = 0.0;                     ///< J − c_p
  std::string solver;                     ///< the graph-matching solver that produced it
  int star_variants = 1;                  ///< NodeAffinity::star_variants of the candidate
};

/// Turns a solver's permutation into a reflection: mutual pairs i ↔ j are kept; in longer
/// cycles, the pairs of highest node affinity whose ends are both free are kept, greedily (the
/// paper's "remove the extra correspondences based on node affinity"); the rest match
/// themselves.
std::vector<std::array<int, 2>> involutive_pairs(const std::vector<int>& assignment,
                                                 const Eigen::MatrixXd& K);

/// c_p = Σ_{unused segments} l²/(2σ_p²): edges of P and of the skeleton paths between matched
/// pairs are used; every branch's unused length is cut into pieces of `segment_length`.
double unused_segment_penalty(const EndNodeContext& ctx, const std::vector<int>& path,
                              const std::vector<std::array<int, 2>>& pairs,
                              const ScoreOptions& options = {});

/// Scores the matching `assignment` about `path`: cleans it, recomputes J for the involution,
/// subtracts c_p.
SelfMatching score_matching(const EndNodeContext& ctx, const std::vector<int>& path,
                            const NodeAffinity& affinity, const MatchingProblem& problem,
                            const std::vector<int>& assignment, const ScoreOptions& options = {});

}  // namespace skelsym
