#pragma once
/// \file
/// Skeleton clean-up: removing short terminal spurs and contracting short junction-to-junction
/// branches. Raw contraction skeletons carry many tiny side branches (man.off: 16 end nodes
/// raw, 5 after pruning spurs under 5% of the diagonal), and every spurious end node is a
/// sample the backbone matching must explain.

#include <vector>

#include "skelsym/core/types.h"
#include "skelsym/skeleton/key_graph.h"
#include "skelsym/skeleton/skeleton_graph.h"

namespace skelsym {

/// Parameters of `prune_short_branches`.
struct PruneOptions {
  /// Terminal branches (end node → junction) shorter than this fraction of the skeleton's
  /// bounding-box diagonal are removed. The diagonal is measured once, before pruning.
  double min_branch_length = 0.05;
  /// Prune only if the skeleton has more than this many end nodes; 0 = always. SIS reads as
  /// pruning only skeletons with more than 50 end nodes: pass 50 for that reading.
  int only_above_end_nodes = 0;
  /// Never remove a branch if that would leave fewer end nodes than this (at least 2).
  int min_end_nodes = 2;
};

/// What `prune_short_branches` did. Ids in `removed_branches` / `removed_nodes` are the input's.
struct PruneResult {
  bool applied = false;           ///< false when `only_above_end_nodes` skipped pruning
  double threshold = 0.0;         ///< absolute length limit used, input units
  int end_nodes_before = 0;
  int end_nodes_after = 0;
  std::vector<Branch> removed_branches;  ///< in removal order; `to` is the junction kept
  std::vector<int> removed_nodes;        ///< ascending
  std::vector<int> old_to_new;           ///< #N_input new id of each node, -1 if removed
};

/// \throw InvalidInput if `options` is out of range (negative `min_branch_length`,
///        `min_end_nodes` < 2); what `prune_short_branches` checks first.
void check_prune_options(const PruneOptions& options);

/// Removes short terminal branches, shortest first (ties: smaller end-node id), recomputing
/// the key graph after every removal, because a removal can turn a junction into a degree-2
/// node and so lengthen its neighbouring branches.
///
/// Removing a spur never disconnects the graph. The samples of removed nodes move to the
/// junction the spur hung from, so every shape sample still maps to exactly one node (lists
/// stay sorted); `radius` / `sdf` are compacted; surviving nodes are renumbered compactly in
/// their old order and surviving edges keep their order.
/// \param g the skeleton, modified in place
/// \throw InvalidInput if `g` is malformed or the options are out of range
///        (negative `min_branch_length`, `min_end_nodes` < 2).
PruneResult prune_short_branches(SkeletonGraph& g, const PruneOptions& options = {});

/// Parameters of `collapse_end_forks`. Measured on the data set: docs/skeleton.md.
struct ForkOptions {
  /// Bumps on a blob: the fork collapses when every one of its end branches keeps its surface
  /// samples within this multiple of the junction's radius from the junction. The three spurs
  /// on the KIDS head dome reach 1.13–1.42 radii; the shortest real limbs of the data set
  /// (Spot's legs) 1.63. 0 = off.
  double max_reach_ratio = 1.5;
  /// Digits of a limb: the fork collapses when every one of its end branches is shorter than
  /// this fraction of the fork's stem (the one other branch at the junction). Toes and claws
  /// of the armadillos and the KIDS fingers measure 0.12–0.18, the dinosaur's claws
  /// 0.19–0.24, ears and heads 0.59 and more. 0 = off.
  double max_digit_ratio = 0.2;
  /// Never collapse if that would leave fewer end nodes than this (at least 2).
  int min_end_nodes = 2;
};

/// What `collapse_end_forks` did. Ids are the input's.
struct ForkResult {
  std::vector<int> collapsed_junctions;  ///< junctions that became end nodes, in order
  std::vector<Branch> removed_branches;  ///< the end branches removed; `to` is their junction
  std::vector<int> removed_nodes;        ///< ascending
  std::vector<int> old_to_new;           ///< #N_input new id of each node, -1 if removed
};

/// \throw InvalidInput if `options` is out of range (a negative ratio, `min_end_nodes` < 2);
///        what `collapse_end_forks` checks first.
void check_fork_options(const ForkOptions& options);

/// Collapses end forks: a junction j with a branch (the stem) beyond which, away from it,
/// the graph is a tree with at least two end nodes becomes an end node itself when that tree
/// is either only end branches at j that stay within `max_reach_ratio` × j's radius (bumps
/// on a blob), or no deeper than `max_digit_ratio` × the stem's length (digits of a limb; the
/// tree may hang from several junctions a hair apart, as fingers the skeletonizer split).
///
/// Why: contraction leaves a round blob at the end of a part (a head dome) as two or three
/// spurs of about the blob's radius, and a hand or foot as one end node on one side and as a
/// fork of claws or toes on the other. The length threshold of `prune_short_branches` cannot
/// tell either from short real limbs, and backbone detection pairs the spurs with each other
/// or cannot pair the forked foot with its single-ended partner (docs/backbone.md).
/// Repeats until nothing changes (a collapsed junction can complete the next fork). Samples
/// of removed nodes move to the junction; renumbering as in `prune_short_branches`.
/// \param sample_positions positions of the samples the nodes' `samples` index (the surface
///        vertices)
/// \throw InvalidInput if `g` is malformed, has no samples or radii, a sample id is out of
///        range, or the options are out of range.
ForkResult collapse_end_forks(SkeletonGraph& g, const MatX3d& sample_positions, const ForkOptions& options = {});

/// Parameters of `contract_short_inner_branches`.
struct ContractOptions {
  /// Junction-to-junction branches shorter than this fraction of the bounding-box diagonal are
  /// contracted; 0 = off. Close junctions are usually one joint split by the skeletonizer.
  double min_branch_length = 0.0;
};

/// What `contract_short_inner_branches` did. Ids are the input's.
struct ContractResult {
  double threshold = 0.0;                   ///< absolute length limit used, input units
  std::vector<Branch> contracted_branches;  ///< in contraction order
  std::vector<int> old_to_new;              ///< #N_input new id of each node (merged nodes share one)
};

/// Contracts short branches between two different junctions into one node at the branch's
/// arc-length midpoint, shortest first (ties: smaller `from`, then `to`). The merged node keeps
/// the smaller junction's place in the id order and gets the union of the samples, the mean
/// radius of the two junctions and the mean of their finite sdf values. Where two junctions
/// were joined by parallel branches, a contraction can produce a duplicate edge or a
/// self-loop; those are dropped.
/// \throw InvalidInput if `g` is malformed or `min_branch_length` is negative.
ContractResult contract_short_inner_branches(SkeletonGraph& g, const ContractOptions& options = {});

}  // namespace skelsym
