#pragma once
/// \file
/// Skeleton clean-up: removing short terminal spurs and contracting short junction-to-junction
/// branches. Raw contraction skeletons carry many tiny side branches (man.off: 16 end nodes
/// raw, 5 after pruning spurs under 5% of the diagonal), and every spurious end node is a
/// sample the backbone matching must explain.

#include <vector>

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
