#pragma once
/// \file
/// Curve skeleton of a closed triangle mesh by mean-curvature-flow contraction
/// \cite tagliasacchi2012mcf, through CGAL's `Mean_curvature_flow_skeletonization`.
///
/// SIS §3 extracts 3D skeletons with the Laplacian contraction of Au et al. \cite au2008skeleton;
/// MCF is its successor by the same line of work (same contraction idea, better centred,
/// fewer spurious branches) and is what CGAL ships. Its parameters are tied to the symbols of
/// the MCF paper below; defaults are CGAL's, which are that paper's.

#include "skelsym/core/progress.h"
#include "skelsym/core/surface_mesh.h"
#include "skelsym/skeleton/skeleton_graph.h"

namespace skelsym {

/// Parameters of the MCF contraction. Lengths are fractions of the mesh's bounding-box
/// diagonal, so the defaults hold for any scale.
struct McfOptions {
  double w_H = 0.1;  ///< ω_H, quality/speed trade-off: larger contracts faster, less smooth
  double w_M = 0.2;  ///< ω_P (CGAL "medially centered speed tradeoff"): pull towards the medial axis
  bool medially_centered = true;      ///< use Voronoi poles to centre the skeleton
  double max_triangle_angle_deg = 110.0;  ///< α_TH: triangles with a larger angle are split
  double min_edge_length = 0.002;     ///< edges shorter than this (× diagonal) are collapsed
  int max_iterations = 500;           ///< contraction iterations at most
  double area_variation_factor = 1e-4;  ///< Δ_A: stop when the area changes less than this × original area
  ProgressCallback progress;          ///< stage "skeleton", fraction = iterations / max_iterations
};

/// What the contraction produced besides the graph.
struct McfResult {
  SkeletonGraph skeleton;  ///< samples = vertex ids of the mesh that was contracted
  int iterations = 0;      ///< contraction iterations run
  bool converged = false;  ///< stopped by the area criterion, not by max_iterations
  double seconds = 0.0;
};

/// Contracts `mesh` to its curve skeleton.
/// \param mesh closed, manifold triangle mesh (see `check_mesh`, `repair_for_skeleton`)
/// \pre mesh is closed: CGAL's own check is compiled out with NDEBUG and an open mesh then
///      yields a silently wrong skeleton, so this function checks it in every build type.
/// \throw InvalidInput if the mesh is empty, open or non-manifold.
/// \throw SolverError if CGAL fails during contraction.
McfResult mcf_skeleton(const SurfaceMesh& mesh, const McfOptions& options = {});

}  // namespace skelsym
