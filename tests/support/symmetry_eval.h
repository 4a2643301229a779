#pragma once
/// \file
/// Measurements that the symmetrization tests use: surface geodesics, the TOSCA / KIDS
/// ground-truth symmetry files, the Kim et al. score of a symmetric map, limb lengths and
/// thicknesses on generated figures, and face validity after a deformation.
/// Definitions, accuracy and measured numbers: docs/symmetry_eval.md. Test code, not installed.

#include <array>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "skelsym/core/surface_mesh.h"
#include "skelsym/mesh/mesh_check.h"
#include "support/figure_generator.h"

namespace skelsym::test {

// ---------------------------------------------------------------------------------------------
// Geodesics
// ---------------------------------------------------------------------------------------------

/// \brief Approximate geodesic distances on a triangle mesh, for many queries on one mesh.
///
/// A Dijkstra-ordered fast marching: a vertex is settled in order of distance, and each
/// triangle with two settled corners updates its third corner from the planar "virtual
/// source" that is at the two settled distances (the ray must cross the settled edge, else
/// the update falls back to the edges). Against analytic geodesics (docs/symmetry_eval.md):
/// mean error 0.2% or less, at most 1.5% even with sliver triangles, where edge-only Dijkstra
/// overestimates by 7-9%. The adjacency is built once;
/// each query costs O(k log k) in the number k of vertices it reaches, not O(#V), so small
/// radii and near targets are cheap.
///
/// Works on open and non-manifold meshes (it only walks faces); vertices that no path
/// reaches get +infinity.
class GeodesicSolver {
 public:
  /// \param mesh  #V by 3 positions, #F by 3 indices; positions are copied, so `mesh` may die
  /// \throw InvalidInput when a face index is outside [0, #V).
  explicit GeodesicSolver(const SurfaceMesh& mesh);

  /// \brief Runs a query and keeps its result inside the solver (read it with
  /// settled_distance); no #V-sized output, so many small queries on a large mesh stay cheap.
  /// Parameters as for `distances`.
  void query(const std::vector<int>& sources, double max_radius = -1.0,
             const std::vector<int>& targets = {});

  /// \brief Distances from the nearest of `sources` to every vertex.
  /// \param sources     vertex ids in [0, #V) (at least one)
  /// \param max_radius  stop once every vertex closer than this is settled; farther vertices
  ///                    get +infinity (a bounded query touches only the vertices it reaches)
  /// \param targets     if not empty, also stop once all of these are settled (their values
  ///                    and all smaller ones are final; the rest of the output is +infinity)
  /// \return #V distances, mesh units
  /// \throw InvalidInput for an empty or out-of-range source or target.
  std::vector<double> distances(const std::vector<int>& sources, double max_radius = -1.0,
                                const std::vector<int>& targets = {});

  /// \brief Distance from the nearest of `sources` to `target`, stopping as soon as it is
  /// known (or at `max_radius`: then +infinity).
  double distance(const std::vector<int>& sources, int target, double max_radius = -1.0);

  /// Distance of `v` in the last query, +infinity when that query did not settle it; O(1),
  /// for callers that run many small queries on a large mesh and read a few values each.
  [[nodiscard]] double settled_distance(int v) const { return settled_[v] ? dist_[v] : kUnreached; }

  [[nodiscard]] int num_vertices() const { return static_cast<int>(P_.size()); }
  /// Number of vertices settled by the last query (a cost measure for tests).
  [[nodiscard]] int last_settled() const { return last_settled_; }

 private:
  void reset();
  void check_vertex(int v, const char* what) const;

  static constexpr double kUnreached = std::numeric_limits<double>::infinity();
  std::vector<Vec3> P_;
  std::vector<int> corner_start_;  // CSR: per vertex, its incident faces' other corners
  std::vector<std::array<int, 2>> corners_;
  std::vector<std::array<double, 3>> lengths_;  // per corner entry: |v a|, |v b|, |a b|
  std::vector<double> dist_;                    // +inf except for touched vertices
  std::vector<char> settled_;
  std::vector<char> is_target_;
  std::vector<int> touched_;
  std::vector<std::pair<double, int>> heap_;  // reused between queries
  int last_settled_ = 0;
};

/// \brief One-shot geodesic distances from the nearest of `sources` to every vertex.
/// Builds a GeodesicSolver; use the class directly for many queries on one mesh.
/// \throw InvalidInput for a bad face index or an empty / out-of-range source.
std::vector<double> mesh_geodesic_from(const SurfaceMesh& mesh, const std::vector<int>& sources);

/// Total surface area of the triangles.
double surface_area(const SurfaceMesh& mesh);

// ---------------------------------------------------------------------------------------------
// Ground-truth symmetry files (formats: ../shared/data/SOURCES.md)
// ---------------------------------------------------------------------------------------------

/// \brief The sparse TOSCA-5k self-symmetry of one shape: line k of `<base>.vts` paired with
/// line k of `<base>.sym.vts`, as 0-based (i, j) vertex pairs (j mirrors i).
/// \param base_path    path without extension, e.g. ".../tosca_5k/cat0"
/// \param num_vertices if ≥ 0, every index must be in [0, num_vertices)
/// \throw IoError a file is missing or unreadable.
/// \throw InvalidInput a line is not a positive integer, the files differ in length, or an
///        index is out of range; the message names the file and line.
std::vector<std::array<int, 2>> read_tosca_5k_pairs(const std::string& base_path,
                                                    int num_vertices = -1);

/// \brief A dense per-vertex symmetry map: entry i is the 0-based vertex mirroring vertex i.
///
/// Reads TOSCA `.sym` files (one 1-based index per line) and the KIDS `sym.txt` format (one
/// line of whitespace-separated float-formatted 1-based indices, `6.1000000e+01`); any
/// whitespace layout is accepted, but every number must be an integer value ≥ 1.
/// \param num_vertices if ≥ 0, the map must have exactly this many entries, all in range
/// \throw IoError the file is missing or unreadable.
/// \throw InvalidInput a token is not an integer ≥ 1, the count is wrong or an index is out
///        of range (message names the file and the entry).
std::vector<int> read_tosca_full_sym(const std::string& path, int num_vertices = -1);

/// The (i, sym[i]) pairs of a dense map, optionally only every `stride`-th i (deterministic
/// subsampling of a ground truth).
std::vector<std::array<int, 2>> pairs_from_map(const std::vector<int>& sym, int stride = 1);

// ---------------------------------------------------------------------------------------------
// Scoring a symmetric map (Kim, Lipman, Funkhouser: Blended Intrinsic Maps, 2011, §6)
// ---------------------------------------------------------------------------------------------

/// Options of `score_symmetric_map`. Errors are in units of sqrt(surface area).
struct SymmetryScoreOptions {
  double threshold = 0.05;  ///< the reported "fraction within" uses this error bound
  /// The curve samples fraction-within at curve_step, 2·curve_step, ..., curve_max.
  double curve_step = 0.01;
  double curve_max = 0.25;
  /// Pairs beyond this many are subsampled with an even stride (deterministic); 0 = all.
  int max_pairs = 5000;
  /// Errors are computed exactly up to `exact_radius`; larger ("censored") errors are only
  /// known to exceed it. Their mean is estimated from at most this many of them, computed in
  /// full (evenly spaced), so the mean costs at most this many unbounded geodesic queries
  /// (0 = compute every censored error: an exact mean at a higher cost).
  int max_censored_exact = 64;
  /// Bound of the cheap exact part; must be ≥ curve_max and threshold (it is raised to them).
  double exact_radius = 0.25;
};

/// What `score_symmetric_map` measured.
struct SymmetryMapScore {
  int pairs_total = 0;      ///< ground-truth pairs given
  int pairs_evaluated = 0;  ///< after subsampling
  double threshold = 0.0;
  double fraction_within = 0.0;  ///< fraction of evaluated pairs with error ≤ threshold
  /// Mean error. Exact when `censored == 0` or all censored errors were computed; otherwise
  /// censored errors count with the mean of the computed subsample (mean_is_estimate).
  double mean_error = 0.0;
  bool mean_is_estimate = false;
  /// Median error; exact when it is ≤ exact_radius, else it is reported as exact_radius and
  /// median_is_bound says it is only a lower bound.
  double median_error = 0.0;
  bool median_is_bound = false;
  int censored = 0;     ///< pairs with error > exact_radius
  int unreachable = 0;  ///< pairs whose two vertices are not connected (error = inf)
  std::vector<double> curve_thresholds;  ///< 0.01, 0.02, ..., 0.25 by default
  std::vector<double> curve_fraction;    ///< fraction within each threshold
  double area_scale = 0.0;               ///< sqrt(surface area), the error unit, mesh units
  double seconds = 0.0;
};

/// \brief The Kim et al. protocol: for each ground-truth pair (i, j) the error is the
/// geodesic distance on `mesh` between sym[i] and j, divided by sqrt(area of `mesh`).
///
/// Cost: pairs are grouped by j and one bounded geodesic query runs per distinct j, stopping
/// when all its sym[i] are settled or at exact_radius; good maps therefore cost almost
/// nothing, a bad map at most #distinct j × (the disc of radius exact_radius).
/// \param mesh      the mesh the map lives on (#V vertices)
/// \param sym       #V entries in [0, #V): sym[i] is the vertex mirroring i
/// \param gt_pairs  0-based (i, j) pairs, j being the true mirror of i
/// \throw InvalidInput on a size mismatch or an out-of-range index.
SymmetryMapScore score_symmetric_map(const SurfaceMesh& mesh, const std::vector<int>& sym,
                                     const std::vector<std::array<int, 2>>& gt_pairs,
                                     const SymmetryScoreOptions& options);

/// `score_symmetric_map` with default options except `threshold`.
SymmetryMapScore score_symmetric_map(const SurfaceMesh& mesh, const std::vector<int>& sym,
                                     const std::vector<std::array<int, 2>>& gt_pairs,
                                     double threshold = 0.05);

/// What `geodesic_distortion` measured.
struct GeodesicDistortion {
  /// Mean over ordered landmark pairs (a, b), a ≠ b, of |d(a, b) − d(f(a), f(b))|, in units
  /// of sqrt(surface area): 0 for an isometry of the mesh's (discrete) metric.
  double mean = 0.0;
  int landmarks = 0;    ///< landmarks a used (the pairs, evenly thinned)
  int unreachable = 0;  ///< landmark pairs left out: some distance was infinite
};

/// \brief How far a self-map is from preserving geodesic distances, on landmarks.
///
/// An intrinsic symmetry is an isometry, so this measures a symmetric map against the surface
/// itself, without a ground truth; and it measures a ground truth too. The landmarks are the
/// vertices a of `pairs`, the pairs evenly thinned to at most `max_landmarks`; cost: two full
/// geodesic queries per landmark (one from a, one from f(a)).
/// \param pairs (a, f(a)) pairs: a ground truth's, or `{a, sym[a]}` for a map `sym`
/// \throw InvalidInput for an index outside the mesh or max_landmarks < 2.
GeodesicDistortion geodesic_distortion(const SurfaceMesh& mesh,
                                       const std::vector<std::array<int, 2>>& pairs,
                                       int max_landmarks = 100);

/// `geodesic_distortion` of a dense map `sym` at the first vertices of `at` (a ground truth's
/// pairs, so that a map and the ground truth are measured on the same landmarks).
GeodesicDistortion geodesic_distortion(const SurfaceMesh& mesh, const std::vector<int>& sym,
                                       const std::vector<std::array<int, 2>>& at,
                                       int max_landmarks = 100);

/// \brief Fraction of i with sym[sym[i]] != i (0 for an involution).
/// \throw InvalidInput when an entry is outside [0, sym.size()).
double involution_violation(const std::vector<int>& sym);

// ---------------------------------------------------------------------------------------------
// Limbs of generated figures
// ---------------------------------------------------------------------------------------------

/// Options of `sample_limbs`; lengths in multiples of the limb's base radius r_b.
struct LimbSamplingOptions {
  /// The root ring sits this far (× r_b) along the axis beyond the limb's start: joints[1]
  /// (the girdle end) for a paired limb, the point where the axis leaves the body tube for
  /// head and tail. Vertices before it (girdle, blend zone) are not part of the limb.
  double root_offset = 1.5;
  /// Axial width of a cross-section ring (× r_b of the shorter limb of a pair).
  double ring_width = 0.5;
  /// Rings whose centre is within this × r·tan(θ/2) (+ half a ring) of an interior joint bent
  /// by θ are not used: there part of the surface is closer to the other segment or to the
  /// joint itself, so the band of closest axis points is not a planar section.
  double joint_clearance = 1.0;
  /// Thickness rings start where the limb tube is farther than blend_radius × r_b (+ half a
  /// ring) from the body tube, beyond the smooth union. Must match FigureOptions::blend.
  double blend_radius = 1.0;
};

/// The vertex sets of one limb, fixed on the input figure and usable on any mesh with the
/// same vertex ids.
///
/// Positions along a limb are fractions φ of its *visible axis*, from its start (joints[1]
/// for a paired limb) at φ = 0 to the tip joint (the centre of the round end) at φ = 1. The
/// two limbs of a pair get rings at the same fractions, so that their thickness is compared
/// at corresponding cross-sections and their length over the same share of the axis.
struct LimbSample {
  int limb_id = -1;
  std::vector<int> vertices;  ///< limb vertices beyond the root ring (input ids)
  std::vector<int> root;      ///< the root ring: where the limb leaves the body
  int tip = -1;               ///< the vertex farthest along the last segment (surface apex)
  /// Cross-section rings from root to tip (vertex ids), their fraction φ, and whether they
  /// enter the length (off joints, enough vertices on both limbs of a pair) and the
  /// thickness (also beyond the blend zone on both limbs).
  std::vector<std::vector<int>> rings;
  std::vector<double> ring_phi;
  std::vector<int> ring_segment;  ///< axis segment (index into joints) of each ring's centre
  std::vector<double> joint_phi;  ///< φ of every joint (joints[0] is negative for paired limbs)
  std::vector<char> ring_for_length;
  std::vector<char> ring_for_thickness;
  double root_s = 0.0;  ///< arc-length parameter (along joints) of the root ring
  // Ground truth of the input model, for comparisons:
  double visible_length = 0.0;  ///< axis length from the limb's start to the tip joint
  double expected_geodesic_length =
      0.0;                          ///< (axis from root_s to the tip joint) + π/2 · radius_tip
  double expected_thickness = 0.0;  ///< mean model radius at the thickness rings
};

/// Per-limb samples of a figure (same order as Figure::limbs).
struct LimbSampling {
  std::vector<LimbSample> limbs;
  int num_vertices = 0;  ///< vertex count of the input mesh

  /// The sample of limb `id`, or nullptr.
  [[nodiscard]] const LimbSample* limb(int id) const;
};

/// One limb measured on some mesh.
struct LimbMeasure {
  int limb_id = -1;
  /// Visible axis length (start to tip joint), estimated on the mesh: the length of the
  /// polyline through the centroids of the length rings (with each bend rebuilt from the
  /// straight runs of centroids on both sides of it), divided by the fraction of the axis it
  /// spans (φ_last − φ_first, the same for both limbs of a pair). Follows the axis through
  /// bends, so it barely depends on the pose; on the input it is ≈ LimbSample::visible_length.
  /// 0 when fewer than 2 rings qualify.
  double length = 0.0;
  /// Geodesic distance on the mesh from the root ring to the tip vertex. Depends on the pose:
  /// the shortest path cuts the inside of every bend (docs/symmetry_eval.md).
  double geodesic_length = 0.0;
  /// Mean over the thickness rings of the ring radius: mean distance of the ring's vertices to
  /// its centroid within the ring's best-fit plane (no axis needed); 0 when no ring qualifies.
  double thickness = 0.0;
  int length_rings = 0;  ///< rings that entered `length`
  int rings_used = 0;    ///< rings that entered `thickness`
};

/// \brief Finds, on the input figure, each limb's vertices, root ring, tip vertex and rings.
///
/// A vertex belongs to the tube (body or limb) with the smallest tube distance to it
/// (distance to the axis minus the model radius there); a limb keeps its vertices whose axis
/// parameter is beyond the root ring. Needs the figure's own mesh (fig.mesh). A short limb (a
/// human's head) may have too few rings off its joints and beyond its blend zone: it then gets
/// `length` and `thickness` 0 (length_rings < 2, rings_used = 0), but a geodesic length.
/// \throw InvalidInput when a limb ends up with no root ring or no tip vertex (the mesh is
///        not the figure's own).
LimbSampling sample_limbs(const Figure& figure, const LimbSamplingOptions& options = {});

/// \brief Measures every sampled limb on `mesh`, which must have the input's vertex ids (a
/// deformed copy, e.g. a symmetrized output). Uses only `mesh`'s positions and faces.
/// \throw InvalidInput when #V differs from the sampled input.
std::vector<LimbMeasure> measure_limbs(const LimbSampling& sampling, const SurfaceMesh& mesh);

// ---------------------------------------------------------------------------------------------
// Face validity after a deformation
// ---------------------------------------------------------------------------------------------

/// Thresholds of `compare_faces`.
struct DeformationCheckOptions {
  /// A face counts as flipped when the dot product of its unit normals before and after is
  /// below this (0: turned by more than 90°).
  double flip_dot = 0.0;
  /// A face of `after` is degenerate when its area is below this × (bbox diagonal of after)²
  /// or its smallest angle is below min_angle_deg.
  double degenerate_relative_area = 1e-12;
  double min_angle_deg = 0.1;
};

/// What `compare_faces` found.
struct DeformationCheck {
  int faces = 0;
  int flipped = 0;            ///< normal turned past flip_dot (degenerate faces excluded)
  int degenerate = 0;         ///< degenerate in `after` (tiny area or sliver)
  int degenerate_before = 0;  ///< the same test on `before` (generated figures have a few slivers)
  int new_degenerate = 0;     ///< degenerate in `after` but not in `before`
  double min_normal_dot = 1.0;  ///< over faces non-degenerate in both
  double mean_normal_dot = 1.0;
  bool closed_manifold = false;  ///< `after` has no boundary and no non-manifold edge/vertex
  MeshCheck after_check;         ///< check_mesh(after) in full
};

/// \brief Compares face i of `before` with face i of `after` (same vertex and face counts;
/// a symmetrized mesh keeps the input's faces).
/// \throw InvalidInput when the vertex or face counts differ or an index is out of range.
DeformationCheck compare_faces(const SurfaceMesh& before, const SurfaceMesh& after,
                               const DeformationCheckOptions& options = {});

}  // namespace skelsym::test
