#pragma once
/// \file
/// Refinement of a symmetric vertex map by geodesic consistency: a point and its mirror image
/// lie at the same geodesic distances from mirrored landmarks (an intrinsic symmetry is an
/// isometry). Landmark pairs are taken from the map itself (farthest-point samples among its
/// mutual pairs), those that break the consistency with the others are pruned (the "geodesic
/// consistency" of SIS §5.2's correspondence pruning), and then each vertex's image is chosen
/// near its current one by the landmarks' distances, as a greedy mutual matching so that the
/// result stays close to an involution. Measured on TOSCA (docs/symmetrize.md, "Geodesic map
/// refinement"). The cost is 2 × `landmarks` single-source shortest-path searches over the
/// whole mesh and a few hundred landmark distances per candidate, so `symmetrize` runs it only
/// when asked; it is meant for meshes up to some 50k vertices.

#include <vector>

#include "skelsym/core/surface_mesh.h"

namespace skelsym {

/// Parameters of `refine_symmetric_map`. The defaults were chosen on TOSCA's 13 shapes
/// (docs/symmetrize.md); they are in units of √(surface area), so they do not depend on scale.
struct MapRefinementOptions {
  /// Landmark pairs sampled from the map (before pruning).
  int landmarks = 96;
  /// A landmark pair is dropped while the mean relative disagreement of its distances to the
  /// other pairs' (|d(a, b) − d(a', b')| / (mean + `sigma`)) exceeds this; at most two thirds
  /// are dropped.
  double prune_tolerance = 0.1;
  /// A vertex's new image is sought within this many edge rings of its search centre (below).
  int rings = 2;
  /// Rings for the vertices the first matching leaves over (matched among themselves), counted
  /// at the density of a mesh of `reference_vertices` vertices over the same area: a denser
  /// mesh gets proportionally more, up to `max_density_scale` × (TOSCA-full michael1, 52k
  /// vertices: 3.3 ×), so that about the same patch of surface is searched.
  int leftover_rings = 8;
  int reference_vertices = 5000;
  double max_density_scale = 4.0;
  /// Each vertex offers its this many cheapest candidates to each matching.
  int candidates_per_vertex = 128;
  /// A left-over pair is taken only if its cost is at most this × the larger of the two
  /// vertices' cheapest first-round costs (otherwise they keep that cheapest, one-way).
  double leftover_cost_ratio = 2.5;
  /// Before that, each vertex's search centre walks from its current image to the cheapest
  /// neighbour while that lowers the cost, at most this many steps and this far (× √area)
  /// from the image (0 steps = centred on the image).
  int descent_steps = 20;
  double descent_radius = 0.1;
  /// After the matchings, rounds of pair swaps: two pairs {i, j} and {k, l} become {i, k} and
  /// {j, l} where that lowers their summed cost, k among i's `swap_candidates` cheapest of the
  /// first matching (0 rounds = off). The greedy matching gives a vertex whose good partners
  /// are taken a worse one; TOSCA's 13 shapes refined: mean 97.2 → 98.2% within 0.05
  /// (docs/symmetrize.md, "Geodesic map refinement").
  int swap_rounds = 2;
  int swap_candidates = 16;
  /// Distance differences are weighted by 1 / (distance + sigma · √area): near landmarks
  /// locate a point better than far ones, whose paths cross more of the pose's distortion.
  double sigma = 0.05;
  int threads = 0;  ///< 0 = all hardware threads; the result does not depend on it
};

/// What `refine_symmetric_map` did.
struct MapRefinementResult {
  std::vector<int> map;          ///< the refined map (entry i mirrors vertex i)
  int landmarks_sampled = 0;     ///< landmark pairs before pruning
  int landmarks_kept = 0;        ///< after
  int changed = 0;               ///< vertices whose image changed
  int rings = 0, leftover_rings = 0;  ///< the rings searched, after scaling by density
  double involution_violation = 0;  ///< fraction of i with map[map[i]] ≠ i
};

/// Refines `map` (one entry per vertex of `mesh`, a vertex id each) on `mesh`'s surface.
/// Vertices of other components than a landmark's are judged by the landmarks they reach.
/// \throw InvalidInput if the map's size or an entry does not fit the mesh, or the map has no
///        mutual pair to take landmarks from.
MapRefinementResult refine_symmetric_map(const SurfaceMesh& mesh, const std::vector<int>& map,
                                         const MapRefinementOptions& options = {});

}  // namespace skelsym
