#pragma once
/// \file
/// Quadric-error decimation to a proxy mesh, with the correspondence back to the input.
///
/// MCF skeletonization costs grow faster than linearly with mesh size (12 s at 104k vertices,
/// 65 s at 416k on this machine) while the skeleton's key-node graph is fixed by the shape's
/// coarse structure. Skeletonizing a proxy of 20k–30k faces and mapping the correspondence back
/// keeps that graph (measured in docs/benchmarks.md) at a fraction of the cost.

#include <vector>

#include "skelsym/core/surface_mesh.h"

namespace skelsym {

/// Parameters of the decimation.
struct DecimateOptions {
  int target_faces = 20000;  ///< stop when the proxy has at most this many faces
};

/// A decimated proxy and how its vertices relate to the input's.
struct DecimateResult {
  SurfaceMesh proxy;             ///< geometry only (V, F); a subset of the input vertices
  std::vector<int> proxy_to_input;  ///< per proxy vertex: the input vertex it is (same position)
  /// Per input vertex: the proxy vertex nearest along the input's edges (a geodesic Voronoi
  /// partition seeded at the kept vertices), so that parts that touch in space but not on the
  /// surface (fingers, legs) are never mixed up. -1 for input vertices on no face.
  std::vector<int> input_to_proxy;
  double seconds = 0.0;
};

/// Decimates `mesh` by halfedge collapses under a quadric error metric (Garland–Heckbert,
/// on OpenMesh's halfedge mesh), refusing collapses that turn a face by 90° or more, break
/// manifoldness or touch the boundary. Vertices are never moved, so the proxy is exactly a
/// subset of the input's vertices. Deterministic: ties go to the smaller vertex ids.
/// \pre mesh is a manifold triangle mesh (faces OpenMesh cannot add make it throw)
/// \throw InvalidInput if the mesh is non-manifold.
DecimateResult decimate(const SurfaceMesh& mesh, const DecimateOptions& options = {});

}  // namespace skelsym
