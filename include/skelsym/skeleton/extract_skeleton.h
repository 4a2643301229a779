#pragma once
/// \file
/// The whole skeleton stage for a triangle mesh: checks, repair, (proxy) MCF contraction,
/// correspondence back to the input's vertices, branch pruning and end-node SDF.
/// This is what `skelsym-skeleton` runs and what backbone detection starts from.

#include <string>
#include <vector>

#include "skelsym/core/progress.h"
#include "skelsym/core/surface_mesh.h"
#include "skelsym/mesh/decimate.h"
#include "skelsym/mesh/mesh_check.h"
#include "skelsym/mesh/repair.h"
#include "skelsym/mesh/shape_diameter.h"
#include "skelsym/skeleton/mcf_skeleton.h"
#include "skelsym/skeleton/prune.h"
#include "skelsym/skeleton/skeleton_graph.h"

namespace skelsym {

/// Options of every step; defaults are the papers' (and CGAL's) parameters.
struct SkeletonExtractionOptions {
  RepairOptions repair;  ///< what may be repaired before contraction
  McfOptions mcf;        ///< contraction parameters
  PruneOptions prune;    ///< spur removal (SIS §6: remove minor branches)
  ForkOptions forks;     ///< after pruning: end forks of bumps or digits collapse to one end node

  /// Skeletonize a decimated proxy when the repaired mesh has more faces than this
  /// (0 = never). Measured (docs/benchmarks.md, "The proxy size and threshold"): full-mesh
  /// contraction takes 2.6–7.1 s at 52k–140k faces but 9.2–18.2 s at 200k–208k (its cost grows
  /// faster than linearly), so a 100k-vertex mesh could not go through `skelsym-symmetrize`
  /// in 10 s; a proxy's skeleton can lose minor branches (a cat's third pair, a horse's
  /// ears) and changes the whole chain's result both ways, so meshes up to 150k faces keep
  /// the full contraction.
  int proxy_above_faces = 150000;
  /// Proxy size. 30k faces: over 12 real and refined meshes, 30k-face proxies gave the right
  /// pairs on both armadillos and their 208k-face subdivision, where 20k paired a hand with a
  /// foot (flagged weak), and the better Kim score on TOSCA cat1 and michael1; KIDS did
  /// worse (docs/benchmarks.md).
  DecimateOptions proxy = {30000};

  bool compute_sdf = true;  ///< SDF per end node (needed by backbone detection, SIS §4.1 d_s)
  SdfOptions sdf;
  /// An end node's region for the SDF average: the nodes of its branch within this fraction
  /// of the branch length from the tip (NOTES.md: "the branch tip region").
  double sdf_tip_fraction = 0.25;
  /// Faces sampled per end-node region at most (evenly spaced; the mean is stable well
  /// below this and the cost is linear in it).
  int sdf_max_faces = 100;

  ProgressCallback progress;  ///< stages: "check", "repair", "decimate", "skeleton", "prune", "sdf"
};

/// Per-stage wall-clock times in seconds.
struct SkeletonTimings {
  double check = 0, repair = 0, decimate = 0, skeleton = 0, prune = 0, sdf = 0, total = 0;
};

/// The skeleton and what it took.
struct SkeletonExtractionResult {
  SkeletonGraph skeleton;     ///< samples = vertex ids of the *input* mesh; sdf set on end nodes
  MeshCheck input_check;      ///< the input as read
  RepairReport repair;        ///< what was repaired (nothing for a clean closed mesh)
  bool used_proxy = false;    ///< contraction ran on a decimated proxy
  int contracted_faces = 0;   ///< faces of the mesh that was contracted
  int mcf_iterations = 0;
  bool mcf_converged = false;
  int raw_end_nodes = 0;      ///< end nodes before pruning
  PruneResult prune;
  ForkResult forks;           ///< ids in it are those after pruning
  /// Input vertices that no node stands for: dropped by repair (isolated vertices, removed
  /// components). Empty for a clean mesh.
  std::vector<int> unmapped_vertices;
  SkeletonTimings seconds;
};

/// Extracts the curve skeleton of `mesh`.
/// \throw InvalidInput for an empty or unusable mesh (NaN coordinates, bad indices), several
///        components without `repair.keep_largest_component`, or holes repair may not fill.
/// \throw SolverError if the contraction fails.
SkeletonExtractionResult extract_skeleton(const SurfaceMesh& mesh,
                                          const SkeletonExtractionOptions& options = {},
                                          const std::string& name = "mesh");

}  // namespace skelsym
