#pragma once
/// \file
/// Full correspondence of a skeleton's two sides about its backbone (SIS §5.1, "Skeleton
/// correspondence"): the branches of matched end-node pairs are matched junction by junction
/// (dynamic programming on degree and position ratio, greedily from the shortest branch pair),
/// which cuts them into matched chains; what no pair uses is "unused".

#include <array>
#include <string>
#include <vector>

#include "skelsym/backbone/backbone.h"
#include "skelsym/skeleton/skeleton_graph.h"

namespace skelsym {

/// Parameters of the junction matching. The paper names the two cost terms but gives no
/// weights; these are ours (docs/symmetrize.md).
struct CorrespondenceOptions {
  /// Cost of matching two junctions = |degree difference| + |position-ratio difference| / this.
  double ratio_tolerance = 0.2;
  /// Cost of leaving a junction unmatched. Two junctions are matched when that is cheaper than
  /// leaving both unmatched, i.e. when their cost is below 2 × this.
  double gap_cost = 1.0;
};

/// What a skeleton node is after correspondence.
enum class NodeRole : signed char {
  Unused = -1,  ///< on no matched chain, not on the backbone: a removable segment
  Centre = 0,   ///< on the backbone, or on a stem shared by the two branches of one pair
  SideA = 1,    ///< on a matched chain of side A
  SideB = 2,    ///< on a matched chain of side B
};

/// Two matched chains: a[0] ↔ b[0] and a.back() ↔ b.back() are matched nodes (the joining
/// nodes, matched junctions or end nodes); in between, nodes correspond by arc-length ratio.
struct MatchedChain {
  std::vector<int> a, b;  ///< skeleton node ids, from the end nearer the backbone outwards
  double length_a = 0.0, length_b = 0.0;  ///< input units
  int pair = -1;          ///< the pair (index into SkeletonCorrespondence::pairs) that made it
  int parent = -1;        ///< chain whose outer end is a[0] (and b[0]), or -1 when they are centre nodes
};

/// The correspondence.
struct SkeletonCorrespondence {
  std::vector<int> backbone;       ///< P, node ids
  /// The pairs, oriented so that chains shared by several pairs (a forearm under two
  /// fingers) are on the same side: a_node on side A, b_node on side B. Not ordered by id.
  std::vector<EndNodePair> pairs;
  std::vector<MatchedChain> chains;  ///< parents before children
  std::vector<std::array<int, 2>> junction_pairs;  ///< matched junctions (side A, side B)
  std::vector<NodeRole> role;         ///< #N
  /// #N chain owning the node (its nodes after a[0] / b[0]), -1 for centre and unused nodes.
  std::vector<int> node_chain;
  /// #N arc-length fraction along the owning chain from its inner end (0 at a[0], 1 at the
  /// outer end); 0 for other nodes.
  std::vector<double> node_ratio;
  /// #N for centre nodes: the backbone node they are (or whose stem they are on); −1 otherwise.
  std::vector<int> centre_root;
  std::vector<int> unused_nodes;      ///< ascending
  /// Per pair: the joining nodes of its two branches on P (equal when they share a stem).
  std::vector<std::array<int, 2>> joins;
  std::vector<std::string> warnings;  ///< pairs skipped and why
};

/// Matches the two sides of `g` about `backbone` given the end-node pairs.
/// \throw InvalidInput if the backbone is not a path of `g`, a pair names a node that is not an
///        end node off the backbone, or no pair is left.
SkeletonCorrespondence match_skeleton_sides(const SkeletonGraph& g, const std::vector<int>& backbone,
                                            const std::vector<EndNodePair>& pairs,
                                            const CorrespondenceOptions& options = {});

/// The point at arc-length fraction `ratio` along `chain` (clamped to [0, 1]), and the index i
/// of the chain edge (i, i+1) it lies on.
Vec3 point_at_ratio(const SkeletonGraph& g, const std::vector<int>& chain, double ratio, int* edge = nullptr,
                    double* edge_fraction = nullptr);

/// Cumulative arc length along `chain`: entry i is the length of chain[0 .. i] (input units).
std::vector<double> chain_arclength(const SkeletonGraph& g, const std::vector<int>& chain);

/// `point_at_ratio` with the chain's cumulative arc length `s` (from `chain_arclength`) given,
/// for many queries on one chain: O(log #chain) per query instead of O(#chain).
/// \throw InvalidInput if `s` and `chain` differ in size.
Vec3 point_at_ratio(const SkeletonGraph& g, const std::vector<int>& chain, const std::vector<double>& s, double ratio,
                    int* edge = nullptr, double* edge_fraction = nullptr);

}  // namespace skelsym
