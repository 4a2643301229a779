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
  /// (0 = never). Off below 250k faces: measured (docs/benchmarks.md, "Proxy decimation and
  /// the proxy threshold"), a 20k-face proxy keeps the end nodes but moves them by 2–7% of the
  /// diagonal, can lose minor branches, and changed the whole chain's result both ways; on
  /// CGAL's armadillo and its 208k-face subdivision the backbone then paired a hand with a
  /// foot (flagged weak). Full-mesh contraction takes 3.5–6.3 s at 86k–140k faces and
  /// 15–20 s at 208k, against 1.3–2.5 s with the proxy.
  int proxy_above_faces = 250000;
  DecimateOptions proxy;  ///< proxy size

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
