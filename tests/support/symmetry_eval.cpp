// Evaluation helpers for the symmetrization tests: geodesics, ground-truth files, the Kim et al.
// score, limb measurements and face checks. See docs/symmetry_eval.md.
#include "support/symmetry_eval.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <numeric>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "skelsym/core/exceptions.h"
#include "skelsym/core/normalization.h"
#include "skelsym/core/stopwatch.h"

namespace skelsym::test {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

// Distance at C from the two settled corners A, B of a triangle (planar unfolding), from the
// side lengths e = |AB|, b = |AC|, a = |BC| alone: the virtual source S lies at distances dA,
// dB from A and B on the far side of AB. The update is valid only when the straight ray S→C
// crosses the segment AB; otherwise the wavefront reached C around A or B and the edge updates
// give the answer, so +inf is returned.
double triangle_update(double e, double b, double a, double dA, double dB) {
  if (e <= 0.0) return kInf;
  const double cx = (b * b + e * e - a * a) / (2.0 * e);  // C in the frame A = 0, B = (e, 0)
  const double cy2 = b * b - cx * cx;
  if (cy2 <= 0.0) return kInf;
  const double cy = std::sqrt(cy2);
  const double sx = (dA * dA - dB * dB + e * e) / (2.0 * e);
  const double sy2 = dA * dA - sx * sx;
  if (sy2 < 0.0) return kInf;  // |dA - dB| > |AB|: no consistent planar source
  const double sy = -std::sqrt(sy2);
  const double t = -sy / (cy - sy);
  const double x_cross = sx + t * (cx - sx);
  if (x_cross < 0.0 || x_cross > e) return kInf;
  return std::sqrt((cx - sx) * (cx - sx) + (cy - sy) * (cy - sy));
}

// Min-heap entries (distance, vertex) with lazy deletion.
using HeapItem = std::pair<double, int>;
struct HeapGreater {
  bool operator()(const HeapItem& a, const HeapItem& b) const { return a.first > b.first; }
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Geodesics
// ---------------------------------------------------------------------------------------------

GeodesicSolver::GeodesicSolver(const SurfaceMesh& mesh) {
  const int n = mesh.num_vertices();
  // Positions as plain Vec3: Eigen's row access is bounds-checked in RelWithChecks builds and
  // would double the query time.
  P_.resize(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) P_[v] = mesh.V.row(v).transpose();
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c)
      if (mesh.F(f, c) < 0 || mesh.F(f, c) >= n)
        throw InvalidInput("geodesics: face " + std::to_string(f) + " has vertex index " +
                           std::to_string(mesh.F(f, c)) + " outside [0, " + std::to_string(n) +
                           ")");
  // CSR of (other corner, other corner) per vertex and incident face, by counting sort.
  corner_start_.assign(static_cast<std::size_t>(n) + 1, 0);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) ++corner_start_[static_cast<std::size_t>(mesh.F(f, c)) + 1];
  for (int v = 0; v < n; ++v) corner_start_[v + 1] += corner_start_[v];
  corners_.resize(static_cast<std::size_t>(corner_start_[n]));
  lengths_.resize(corners_.size());
  std::vector<int> fill(corner_start_.begin(), corner_start_.end() - 1);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int v = mesh.F(f, c), a = mesh.F(f, (c + 1) % 3), b = mesh.F(f, (c + 2) % 3);
      lengths_[fill[v]] = {(P_[a] - P_[v]).norm(), (P_[b] - P_[v]).norm(), (P_[b] - P_[a]).norm()};
      corners_[fill[v]++] = {a, b};
    }
  dist_.assign(static_cast<std::size_t>(n), kInf);
  settled_.assign(static_cast<std::size_t>(n), 0);
  is_target_.assign(static_cast<std::size_t>(n), 0);
}

void GeodesicSolver::check_vertex(int v, const char* what) const {
  if (v < 0 || v >= num_vertices())
    throw InvalidInput(std::string("geodesics: ") + what + " " + std::to_string(v) +
                       " outside [0, " + std::to_string(num_vertices()) + ")");
}

// Only the vertices the last query touched are cleared, so a small query stays small.
void GeodesicSolver::reset() {
  for (const int v : touched_) dist_[v] = kInf, settled_[v] = 0, is_target_[v] = 0;
  touched_.clear();
}

void GeodesicSolver::query(const std::vector<int>& sources, double max_radius,
                           const std::vector<int>& targets) {
  if (sources.empty()) throw InvalidInput("geodesics: no source vertex");
  for (const int s : sources) check_vertex(s, "source");
  for (const int t : targets) check_vertex(t, "target");
  reset();
  std::vector<HeapItem>& heap = heap_;
  heap.clear();
  auto touch = [&](int v) {
    if (dist_[v] == kInf && !is_target_[v]) touched_.push_back(v);
  };
  int remaining = 0;
  for (const int t : targets) {
    if (is_target_[t]) continue;
    touch(t);
    is_target_[t] = 1;
    ++remaining;
  }
  for (const int s : sources) {
    touch(s);
    dist_[s] = 0.0;
    heap.emplace_back(0.0, s);
  }
  const bool bounded = max_radius >= 0.0;
  last_settled_ = 0;
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), HeapGreater{});
    const auto [d, v] = heap.back();
    heap.pop_back();
    if (settled_[v] || d > dist_[v]) continue;
    if (bounded && d > max_radius) break;
    settled_[v] = 1;
    ++last_settled_;
    if (is_target_[v] && --remaining == 0) break;
    for (int k = corner_start_[v]; k < corner_start_[v + 1]; ++k) {
      const std::array<double, 3>& len = lengths_[k];  // |v a|, |v b|, |a b|
      for (int side = 0; side < 2; ++side) {
        const int x = corners_[k][side], y = corners_[k][1 - side];
        if (settled_[x]) continue;
        double cand = d + len[side];
        if (settled_[y])
          cand = std::min(cand, triangle_update(len[1 - side], len[side], len[2], d, dist_[y]));
        if (cand < dist_[x]) {
          touch(x);
          dist_[x] = cand;
          heap.emplace_back(cand, x);
          std::push_heap(heap.begin(), heap.end(), HeapGreater{});
        }
      }
    }
  }
}

std::vector<double> GeodesicSolver::distances(const std::vector<int>& sources, double max_radius,
                                              const std::vector<int>& targets) {
  query(sources, max_radius, targets);
  std::vector<double> out(static_cast<std::size_t>(num_vertices()), kInf);
  for (const int v : touched_)
    if (settled_[v]) out[v] = dist_[v];
  return out;
}

double GeodesicSolver::distance(const std::vector<int>& sources, int target, double max_radius) {
  query(sources, max_radius, {target});
  return settled_distance(target);
}

std::vector<double> mesh_geodesic_from(const SurfaceMesh& mesh, const std::vector<int>& sources) {
  GeodesicSolver solver(mesh);
  return solver.distances(sources);
}

double surface_area(const SurfaceMesh& mesh) {
  double a = 0.0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Vec3 p0 = mesh.V.row(mesh.F(f, 0)).transpose();
    a += 0.5 * (mesh.V.row(mesh.F(f, 1)).transpose() - p0)
                   .cross(mesh.V.row(mesh.F(f, 2)).transpose() - p0)
                   .norm();
  }
  return a;
}

// ---------------------------------------------------------------------------------------------
// Ground-truth files
// ---------------------------------------------------------------------------------------------

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open the file");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw IoError(path + ": read error");
  return s.str();
}

// A 1-based vertex index written as an integer ("61") or a float with an integer value
// ("6.1000000e+01"), returned 0-based; `where` names the place for the message.
int parse_index(const std::string& token, const std::string& where) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(token.c_str(), &end);
  if (end == token.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v) ||
      v != std::floor(v) || v < 1.0 || v > static_cast<double>(std::numeric_limits<int>::max()))
    throw InvalidInput(where + ": '" + token + "' is not a 1-based vertex index (an integer >= 1)");
  return static_cast<int>(v) - 1;
}

void check_range(int index, int num_vertices, const std::string& where) {
  if (num_vertices >= 0 && index >= num_vertices)
    throw InvalidInput(where + ": vertex index " + std::to_string(index + 1) +
                       " (1-based) exceeds the " + std::to_string(num_vertices) +
                       " vertices of the mesh");
}

// One index per non-empty line, as in the .vts files.
std::vector<int> read_index_lines(const std::string& path, int num_vertices) {
  std::istringstream in(read_text(path));
  std::vector<int> out;
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    std::istringstream fields(line);
    std::string token, extra;
    if (!(fields >> token)) continue;  // blank line (e.g. a trailing newline)
    const std::string where = path + ": line " + std::to_string(line_no);
    if (fields >> extra) throw InvalidInput(where + ": expected one vertex index, found more");
    out.push_back(parse_index(token, where));
    check_range(out.back(), num_vertices, where);
  }
  if (out.empty()) throw InvalidInput(path + ": no vertex index in the file");
  return out;
}

}  // namespace

std::vector<std::array<int, 2>> read_tosca_5k_pairs(const std::string& base_path,
                                                    int num_vertices) {
  const std::vector<int> a = read_index_lines(base_path + ".vts", num_vertices);
  const std::vector<int> b = read_index_lines(base_path + ".sym.vts", num_vertices);
  if (a.size() != b.size())
    throw InvalidInput(base_path + ".vts has " + std::to_string(a.size()) + " indices but " +
                       base_path + ".sym.vts has " + std::to_string(b.size()) +
                       "; they must pair line by line");
  std::vector<std::array<int, 2>> pairs(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) pairs[k] = {a[k], b[k]};
  return pairs;
}

std::vector<int> read_tosca_full_sym(const std::string& path, int num_vertices) {
  std::istringstream in(read_text(path));
  std::vector<int> sym;
  std::string token;
  while (in >> token) {
    const std::string where = path + ": entry " + std::to_string(sym.size() + 1);
    sym.push_back(parse_index(token, where));
    check_range(sym.back(), num_vertices, where);
  }
  if (sym.empty()) throw InvalidInput(path + ": no vertex index in the file");
  if (num_vertices >= 0 && static_cast<int>(sym.size()) != num_vertices)
    throw InvalidInput(path + ": " + std::to_string(sym.size()) + " entries for a mesh of " +
                       std::to_string(num_vertices) +
                       " vertices; a per-vertex map needs one per vertex");
  const int n = static_cast<int>(sym.size());
  for (std::size_t i = 0; i < sym.size(); ++i)
    if (sym[i] >= n)
      throw InvalidInput(path + ": entry " + std::to_string(i + 1) + " points to vertex " +
                         std::to_string(sym[i] + 1) + " of a " + std::to_string(n) + "-entry map");
  return sym;
}

std::vector<std::array<int, 2>> pairs_from_map(const std::vector<int>& sym, int stride) {
  std::vector<std::array<int, 2>> pairs;
  for (std::size_t i = 0; i < sym.size(); i += static_cast<std::size_t>(std::max(1, stride)))
    pairs.push_back({static_cast<int>(i), sym[i]});
  return pairs;
}

// ---------------------------------------------------------------------------------------------
// Map score
// ---------------------------------------------------------------------------------------------

namespace {

void check_map(const std::vector<int>& sym, int n, const char* who) {
  if (static_cast<int>(sym.size()) != n)
    throw InvalidInput(std::string(who) + ": the map has " + std::to_string(sym.size()) +
                       " entries for " + std::to_string(n) + " vertices");
  for (std::size_t i = 0; i < sym.size(); ++i)
    if (sym[i] < 0 || sym[i] >= n)
      throw InvalidInput(std::string(who) + ": map entry " + std::to_string(i) + " = " +
                         std::to_string(sym[i]) + " is outside [0, " + std::to_string(n) + ")");
}

// Indices 0..n-1 thinned to at most `limit` evenly spaced ones (all when limit <= 0).
std::vector<std::size_t> even_subsample(std::size_t n, int limit) {
  std::vector<std::size_t> idx;
  if (limit <= 0 || n <= static_cast<std::size_t>(limit)) {
    idx.resize(n);
    std::iota(idx.begin(), idx.end(), std::size_t{0});
    return idx;
  }
  for (int k = 0; k < limit; ++k)
    idx.push_back(static_cast<std::size_t>(k) * n / static_cast<std::size_t>(limit));
  return idx;
}

}  // namespace

SymmetryMapScore score_symmetric_map(const SurfaceMesh& mesh, const std::vector<int>& sym,
                                     const std::vector<std::array<int, 2>>& gt_pairs,
                                     const SymmetryScoreOptions& options) {
  const Stopwatch clock;
  const int n = mesh.num_vertices();
  check_map(sym, n, "score_symmetric_map");
  for (std::size_t k = 0; k < gt_pairs.size(); ++k)
    for (const int v : gt_pairs[k])
      if (v < 0 || v >= n)
        throw InvalidInput("score_symmetric_map: ground-truth pair " + std::to_string(k) +
                           " has vertex " + std::to_string(v) + " outside [0, " +
                           std::to_string(n) + ")");
  if (gt_pairs.empty()) throw InvalidInput("score_symmetric_map: no ground-truth pair");
  if (!(options.curve_step > 0.0) || !(options.curve_max >= options.curve_step))
    throw InvalidInput("score_symmetric_map: need 0 < curve_step <= curve_max");

  SymmetryMapScore s;
  s.pairs_total = static_cast<int>(gt_pairs.size());
  s.threshold = options.threshold;
  s.area_scale = std::sqrt(surface_area(mesh));
  if (!(s.area_scale > 0.0)) throw InvalidInput("score_symmetric_map: the mesh has zero area");
  const double exact = std::max({options.exact_radius, options.curve_max, options.threshold});

  const std::vector<std::size_t> chosen = even_subsample(gt_pairs.size(), options.max_pairs);
  s.pairs_evaluated = static_cast<int>(chosen.size());
  std::vector<double> err(chosen.size(), kInf);  // +inf = censored (error > exact)

  // One bounded query per distinct target j, with all sym[i] of its pairs as early-exit targets.
  // A pair whose straight-line distance already exceeds the bound is censored without a query:
  // a geodesic is never shorter than the chord. This keeps bad maps (most pairs far) cheap.
  std::vector<std::size_t> order(chosen.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return gt_pairs[chosen[a]][1] < gt_pairs[chosen[b]][1];
  });
  const double bound = exact * s.area_scale;
  GeodesicSolver solver(mesh);
  std::vector<int> targets;
  std::vector<std::size_t> queried;
  for (std::size_t g = 0; g < order.size();) {
    const int j = gt_pairs[chosen[order[g]]][1];
    targets.clear();
    queried.clear();
    for (; g < order.size() && gt_pairs[chosen[order[g]]][1] == j; ++g) {
      const int target = sym[gt_pairs[chosen[order[g]]][0]];
      if ((mesh.V.row(target) - mesh.V.row(j)).norm() > bound) continue;  // censored
      targets.push_back(target);
      queried.push_back(order[g]);
    }
    if (targets.empty()) continue;
    solver.query({j}, bound, targets);
    for (std::size_t q = 0; q < queried.size(); ++q)
      err[queried[q]] = solver.settled_distance(targets[q]) / s.area_scale;
  }

  // Curve, fraction within, median: censored errors are known to exceed every threshold.
  const double count = static_cast<double>(err.size());
  auto fraction_within = [&](double t) {
    return static_cast<double>(
               std::count_if(err.begin(), err.end(), [t](double e) { return e <= t; })) /
           count;
  };
  s.fraction_within = fraction_within(options.threshold);
  for (int k = 1; k * options.curve_step <= options.curve_max + 1e-12; ++k) {
    s.curve_thresholds.push_back(k * options.curve_step);
    s.curve_fraction.push_back(fraction_within(s.curve_thresholds.back()));
  }
  std::vector<double> sorted = err;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted.size() % 2
                            ? sorted[sorted.size() / 2]
                            : 0.5 * (sorted[sorted.size() / 2 - 1] + sorted[sorted.size() / 2]);
  s.median_is_bound = !std::isfinite(median);
  s.median_error = s.median_is_bound ? exact : median;

  // Mean: exact errors plus the censored ones, computed in full for an evenly spaced subset.
  std::vector<std::size_t> censored;
  double sum = 0.0;
  for (std::size_t k = 0; k < err.size(); ++k) {
    if (std::isfinite(err[k]))
      sum += err[k];
    else
      censored.push_back(k);
  }
  s.censored = static_cast<int>(censored.size());
  if (!censored.empty()) {
    const std::vector<std::size_t> pick =
        even_subsample(censored.size(), options.max_censored_exact);
    double censored_sum = 0.0;
    int unreachable = 0;
    for (const std::size_t p : pick) {
      const auto& pr = gt_pairs[chosen[censored[p]]];
      const double e = solver.distance({pr[1]}, sym[pr[0]]) / s.area_scale;
      unreachable += std::isinf(e);
      censored_sum += e;
    }
    s.mean_is_estimate = pick.size() < censored.size();
    s.unreachable = s.mean_is_estimate
                        ? static_cast<int>(std::lround(static_cast<double>(unreachable) *
                                                       censored.size() / pick.size()))
                        : unreachable;
    sum += censored_sum * static_cast<double>(censored.size()) / static_cast<double>(pick.size());
  }
  s.mean_error = sum / count;
  s.seconds = clock.seconds();
  return s;
}

SymmetryMapScore score_symmetric_map(const SurfaceMesh& mesh, const std::vector<int>& sym,
                                     const std::vector<std::array<int, 2>>& gt_pairs,
                                     double threshold) {
  SymmetryScoreOptions o;
  o.threshold = threshold;
  return score_symmetric_map(mesh, sym, gt_pairs, o);
}

GeodesicDistortion geodesic_distortion(const SurfaceMesh& mesh,
                                       const std::vector<std::array<int, 2>>& pairs,
                                       int max_landmarks) {
  if (max_landmarks < 2)
    throw InvalidInput("geodesic_distortion: max_landmarks is " + std::to_string(max_landmarks) +
                       "; two landmarks at least");
  const int n = mesh.num_vertices();
  for (std::size_t k = 0; k < pairs.size(); ++k)
    for (const int v : pairs[k])
      if (v < 0 || v >= n)
        throw InvalidInput("geodesic_distortion: pair " + std::to_string(k) + " has vertex " +
                           std::to_string(v) + ", outside [0, " + std::to_string(n) + ")");
  GeodesicDistortion out;
  const std::vector<std::size_t> pick = even_subsample(pairs.size(), max_landmarks);
  out.landmarks = static_cast<int>(pick.size());
  if (pick.size() < 2) return out;
  GeodesicSolver solver(mesh);
  const double scale = std::sqrt(surface_area(mesh));
  double sum = 0.0;
  long counted = 0;
  for (const std::size_t k : pick) {
    const std::vector<double> from_a = solver.distances({pairs[k][0]});
    const std::vector<double> from_image = solver.distances({pairs[k][1]});
    for (const std::size_t l : pick) {
      if (l == k) continue;
      const double d = from_a[pairs[l][0]], e = from_image[pairs[l][1]];
      if (!std::isfinite(d) || !std::isfinite(e)) {
        ++out.unreachable;
        continue;
      }
      sum += std::abs(d - e);
      ++counted;
    }
  }
  out.mean = counted > 0 ? sum / (static_cast<double>(counted) * scale) : 0.0;
  return out;
}

GeodesicDistortion geodesic_distortion(const SurfaceMesh& mesh, const std::vector<int>& sym,
                                       const std::vector<std::array<int, 2>>& at,
                                       int max_landmarks) {
  check_map(sym, mesh.num_vertices(), "geodesic_distortion");
  std::vector<std::array<int, 2>> pairs;
  pairs.reserve(at.size());
  for (const auto& p : at) {
    if (p[0] < 0 || p[0] >= mesh.num_vertices())
      throw InvalidInput("geodesic_distortion: landmark " + std::to_string(p[0]) +
                         " is outside [0, " + std::to_string(mesh.num_vertices()) + ")");
    pairs.push_back({p[0], sym[p[0]]});
  }
  return geodesic_distortion(mesh, pairs, max_landmarks);
}

double involution_violation(const std::vector<int>& sym) {
  if (sym.empty()) return 0.0;
  check_map(sym, static_cast<int>(sym.size()), "involution_violation");
  std::size_t bad = 0;
  for (std::size_t i = 0; i < sym.size(); ++i) bad += sym[sym[i]] != static_cast<int>(i);
  return static_cast<double>(bad) / static_cast<double>(sym.size());
}

// ---------------------------------------------------------------------------------------------
// Limbs
// ---------------------------------------------------------------------------------------------

namespace {

// A polyline axis with a radius linear per segment, as the generator's tubes.
struct Axis {
  std::vector<Vec3> p;
  std::vector<double> r;    // per point
  std::vector<double> arc;  // arc length at each point
};

Axis limb_axis(const Limb& l) {
  Axis a;
  a.p = l.joints;
  a.arc.assign(a.p.size(), 0.0);
  for (std::size_t i = 1; i < a.p.size(); ++i)
    a.arc[i] = a.arc[i - 1] + (a.p[i] - a.p[i - 1]).norm();
  const double total = a.arc.back();
  for (std::size_t i = 0; i < a.p.size(); ++i)
    a.r.push_back(total > 0 ? l.radius_base + (l.radius_tip - l.radius_base) * a.arc[i] / total
                            : l.radius_base);
  return a;
}

Axis spine_axis(const Figure& fig) {
  Axis a;
  a.p = fig.spine;
  a.r = fig.spine_radius;
  a.arc.assign(a.p.size(), 0.0);
  for (std::size_t i = 1; i < a.p.size(); ++i)
    a.arc[i] = a.arc[i - 1] + (a.p[i] - a.p[i - 1]).norm();
  return a;
}

struct Projection {
  double s = 0.0;         // arc-length parameter of the closest axis point
  double tube = kInf;     // distance to the axis minus the radius there (the generator's field)
  bool interior = false;  // the closest point is strictly inside a segment (not a joint)
};

Projection project(const Axis& a, const Vec3& x) {
  Projection best;
  for (std::size_t i = 0; i + 1 < a.p.size(); ++i) {
    const Vec3 ab = a.p[i + 1] - a.p[i];
    const double len2 = ab.squaredNorm();
    const double raw = len2 > 0 ? (x - a.p[i]).dot(ab) / len2 : 0.0;
    const double t = std::clamp(raw, 0.0, 1.0);
    const double tube = (x - a.p[i] - t * ab).norm() - (a.r[i] + t * (a.r[i + 1] - a.r[i]));
    if (tube < best.tube)
      best = {a.arc[i] + t * (a.arc[i + 1] - a.arc[i]), tube, raw > 0.0 && raw < 1.0};
  }
  return best;
}

Vec3 axis_point(const Axis& a, double s) {
  for (std::size_t i = 0; i + 1 < a.p.size(); ++i)
    if (s <= a.arc[i + 1] || i + 2 == a.p.size()) {
      const double seg = a.arc[i + 1] - a.arc[i];
      const double u = seg > 0 ? std::clamp((s - a.arc[i]) / seg, 0.0, 1.0) : 0.0;
      return a.p[i] + u * (a.p[i + 1] - a.p[i]);
    }
  return a.p.front();
}

double axis_radius(const Axis& a, double s) {
  for (std::size_t i = 0; i + 1 < a.p.size(); ++i)
    if (s <= a.arc[i + 1] || i + 2 == a.p.size()) {
      const double seg = a.arc[i + 1] - a.arc[i];
      const double u = seg > 0 ? std::clamp((s - a.arc[i]) / seg, 0.0, 1.0) : 0.0;
      return a.r[i] + u * (a.r[i + 1] - a.r[i]);
    }
  return a.r.front();
}

// First parameter from `from` on at which `pred` holds, on a fine walk along the axis (the
// last point when it never holds).
double first_s(const Axis& a, double from, const std::function<bool(double)>& pred) {
  constexpr int steps = 1000;
  const double total = a.arc.back();
  for (int k = 0; k <= steps; ++k) {
    const double s = from + (total - from) * k / steps;
    if (pred(s)) return s;
  }
  return total;
}

// Centroid and in-plane mean radius of a ring of points: the plane normal is the direction of
// least variance, so the ring's axial width does not inflate the radius and no axis is needed.
struct RingShape {
  Vec3 centroid = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();  // the local axis direction, up to sign
  double radius = 0.0;
};

RingShape ring_shape(const MatX3d& V, const std::vector<int>& ring) {
  RingShape r;
  for (const int v : ring) r.centroid += V.row(v).transpose();
  r.centroid /= static_cast<double>(ring.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const int v : ring) {
    const Vec3 d = V.row(v).transpose() - r.centroid;
    C += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
  r.normal = eig.eigenvectors().col(0);  // eigenvalues ascending
  for (const int v : ring) {
    const Vec3 d = V.row(v).transpose() - r.centroid;
    r.radius += (d - d.dot(r.normal) * r.normal).norm();
  }
  r.radius /= static_cast<double>(ring.size());
  return r;
}

}  // namespace

const LimbSample* LimbSampling::limb(int id) const {
  for (const LimbSample& l : limbs)
    if (l.limb_id == id) return &l;
  return nullptr;
}

namespace {

// One limb before its rings are placed: axis, where its visible part starts, the root and
// blend-zone parameters, and its vertices with their axis fraction φ.
struct LimbFrame {
  Axis axis;
  double start = 0.0;                                  // arc parameter of φ = 0
  double visible = 0.0;                                // arc length from start to the tip joint
  double width = 0.0;                                  // ring width, arc length
  double phi_lo = 0.0, phi_hi = 1.0, phi_clear = 0.0;  // root ring, last ring, end of blend zone
  std::vector<int>
      ring_candidates;  // vertices beyond the root whose closest axis point is inside a segment
  std::vector<double> candidate_phi;

  [[nodiscard]] double phi(double s) const { return (s - start) / visible; }
  [[nodiscard]] double s(double phi) const { return start + phi * visible; }
};

// Rings at common fractions for a group of limbs (a left/right pair, or one unpaired limb), so
// that the two sides are measured at corresponding places.
void place_rings(const std::vector<std::size_t>& group, const std::vector<LimbFrame>& frames,
                 std::vector<LimbSample>& samples, const LimbSamplingOptions& o) {
  double lo = 0.0, hi = 1.0, clear = 0.0, width_phi = kInf;
  for (const std::size_t k : group) {
    const LimbFrame& f = frames[k];
    lo = std::max(lo, f.phi_lo);
    hi = std::min(hi, f.phi_hi);
    clear = std::max(clear, f.phi_clear);
    width_phi = std::min(width_phi, f.width / f.visible);
  }
  const int n = std::max(1, static_cast<int>(std::floor((hi - lo) / width_phi)));
  const double step = (hi - lo) / n;
  std::vector<std::vector<std::vector<int>>> rings(group.size(), std::vector<std::vector<int>>(n));
  for (std::size_t g = 0; g < group.size(); ++g) {
    const LimbFrame& f = frames[group[g]];
    for (std::size_t c = 0; c < f.ring_candidates.size(); ++c) {
      const int r = static_cast<int>(std::floor((f.candidate_phi[c] - lo) / step));
      if (r >= 0 && r < n) rings[g][r].push_back(f.ring_candidates[c]);
    }
  }
  for (int r = 0; r < n; ++r) {
    const double phi = lo + (r + 0.5) * step;
    bool on_axis = true;
    for (std::size_t g = 0; g < group.size(); ++g) {
      const LimbFrame& f = frames[group[g]];
      on_axis = on_axis && rings[g][r].size() >= 6;
      const double s = f.s(phi);
      // Within r·tan(θ/2) of a joint bent by θ, part of the tube's surface is closer to the
      // other segment (inside) or to the joint itself (outside wedge): not a planar section.
      for (std::size_t j = 1; j + 1 < f.axis.p.size(); ++j) {
        const Vec3 d0 = (f.axis.p[j] - f.axis.p[j - 1]).normalized(),
                   d1 = (f.axis.p[j + 1] - f.axis.p[j]).normalized();
        const double bend = std::acos(std::clamp(d0.dot(d1), -1.0, 1.0));
        const double zone =
            o.joint_clearance * f.axis.r[j] * std::tan(0.5 * std::min(bend, 0.5 * kPi));
        on_axis = on_axis && std::abs(s - f.axis.arc[j]) > zone + 0.5 * step * f.visible;
      }
    }
    for (std::size_t g = 0; g < group.size(); ++g) {
      LimbSample& ls = samples[group[g]];
      const LimbFrame& f = frames[group[g]];
      if (r == 0)
        for (std::size_t j = 0; j < f.axis.arc.size(); ++j)
          ls.joint_phi.push_back(f.phi(f.axis.arc[j]));
      int segment = 0;
      while (segment + 2 < static_cast<int>(f.axis.arc.size()) &&
             f.s(phi) > f.axis.arc[segment + 1])
        ++segment;
      ls.ring_segment.push_back(segment);
      ls.rings.push_back(std::move(rings[g][r]));
      ls.ring_phi.push_back(phi);
      ls.ring_for_length.push_back(on_axis);
      ls.ring_for_thickness.push_back(on_axis && phi - 0.5 * step >= clear);
    }
  }
}

}  // namespace

LimbSampling sample_limbs(const Figure& fig, const LimbSamplingOptions& o) {
  const SurfaceMesh& mesh = fig.mesh;
  const int n = mesh.num_vertices();
  const Axis spine = spine_axis(fig);
  std::vector<Axis> axes;
  for (const Limb& l : fig.limbs) axes.push_back(limb_axis(l));

  // Owner of each vertex: the tube of smallest field value (-1 = body), and its projection.
  std::vector<int> owner(static_cast<std::size_t>(n), -1);
  std::vector<Projection> proj(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) {
    const Vec3 x = mesh.V.row(v).transpose();
    double best = project(spine, x).tube;
    for (std::size_t k = 0; k < axes.size(); ++k) {
      const Projection p = project(axes[k], x);
      if (p.tube < best) best = p.tube, owner[v] = static_cast<int>(k), proj[v] = p;
    }
  }

  LimbSampling out;
  out.num_vertices = n;
  std::vector<LimbFrame> frames(fig.limbs.size());
  for (std::size_t k = 0; k < fig.limbs.size(); ++k) {
    const Limb& limb = fig.limbs[k];
    LimbFrame& f = frames[k];
    f.axis = axes[k];
    const Axis& a = f.axis;
    const double rb = limb.radius_base, total = a.arc.back();
    // The visible limb starts at the girdle end for a paired limb; head and tail have no
    // girdle and start where the axis leaves the body tube.
    f.start =
        limb.kind == LimbKind::Paired && a.p.size() > 2 ? a.arc[1] : first_s(a, 0.0, [&](double s) {
          return project(spine, axis_point(a, s)).tube > 0.0;
        });
    f.visible = total - f.start;
    f.width = o.ring_width * rb;
    // Beyond the smooth union: the limb tube is blend_radius·r_b clear of the body tube.
    const double clear_s = first_s(a, f.start, [&](double s) {
      return project(spine, axis_point(a, s)).tube - axis_radius(a, s) >= o.blend_radius * rb;
    });
    LimbSample ls;
    ls.limb_id = limb.id;
    ls.root_s = f.start + o.root_offset * rb;
    f.phi_lo = f.phi(ls.root_s);
    f.phi_hi = 1.0 - 0.5 * f.width / f.visible;  // the last ring ends where the round cap begins
    f.phi_clear = f.phi(clear_s + 0.5 * f.width);
    for (int v = 0; v < n; ++v) {
      if (owner[v] != static_cast<int>(k)) continue;
      if (std::abs(proj[v].s - ls.root_s) <= 0.5 * f.width) ls.root.push_back(v);
      if (proj[v].s < ls.root_s) continue;
      ls.vertices.push_back(v);
      // At a joint or on the cap the closest axis point is a polyline vertex: not a section.
      if (proj[v].interior)
        f.ring_candidates.push_back(v), f.candidate_phi.push_back(f.phi(proj[v].s));
    }
    // The tip: the limb vertex farthest along the last segment.
    const Vec3 dir = (a.p.back() - a.p[a.p.size() - 2]).normalized();
    double far = -kInf;
    for (const int v : ls.vertices) {
      const double t = (mesh.V.row(v).transpose() - limb.tip).dot(dir);
      if (t > far) far = t, ls.tip = v;
    }
    if (ls.root.empty() || ls.tip < 0)
      throw InvalidInput("sample_limbs: limb " + std::to_string(limb.id) +
                         " has no root ring or tip vertex; is the mesh the figure's own?");
    ls.visible_length = f.visible;
    ls.expected_geodesic_length = total - ls.root_s + 0.5 * kPi * limb.radius_tip;
    out.limbs.push_back(std::move(ls));
  }

  // Rings: per pair at common fractions, per unpaired limb on its own.
  for (std::size_t k = 0; k < fig.limbs.size(); ++k) {
    const Limb& limb = fig.limbs[k];
    if (limb.pair >= 0 && !limb.left) continue;  // placed with its left partner
    std::vector<std::size_t> group = {k};
    for (std::size_t q = 0; q < fig.limbs.size(); ++q)
      if (limb.pair >= 0 && fig.limbs[q].id == limb.pair) group.push_back(q);
    place_rings(group, frames, out.limbs, o);
  }
  for (std::size_t k = 0; k < out.limbs.size(); ++k) {
    LimbSample& ls = out.limbs[k];
    double radius_sum = 0.0;
    int used = 0;
    for (std::size_t r = 0; r < ls.rings.size(); ++r)
      if (ls.ring_for_thickness[r])
        radius_sum += axis_radius(frames[k].axis, frames[k].s(ls.ring_phi[r])), ++used;
    ls.expected_thickness = used > 0 ? radius_sum / used : 0.0;
  }
  return out;
}

namespace {

// Length of the axis through the ring centroids of one limb. Each straight run of rings (one
// axis segment) counts as the chord from its first to its last centroid: summing ring-to-ring
// steps instead would add the centroids' sideways noise (a few mm) as zigzag, about +2% on a
// thin limb. Rings next to a joint are skipped (not planar sections), and the chord across
// such a gap would cut the corner, so the gap is bridged by two legs meeting at the joint:
// their ratio ρ is known from the rings' and the joint's axis fractions, the bend θ between
// them is the angle between the runs' directions, and the law of cosines gives
// chord² = a² (1 + ρ² + 2ρ cos θ), path = a (1 + ρ). A run's direction is the mean of its
// rings' plane normals: each comes from ~70 vertices, so it is steadier than the direction
// between two centroids a ring apart (a 10° error there is +1% on a bent leg). Assumes
// straight bones between joints.
double centroid_chain(const std::vector<Vec3>& c, const std::vector<Vec3>& normal,
                      const std::vector<int>& segment, const std::vector<double>& phi,
                      const std::vector<double>& joint_phi) {
  // Normals oriented from root to tip: along the chain's overall direction.
  const Vec3 along = (c.back() - c.front()).normalized();
  // Runs of consecutive rings on one segment: [begin, end).
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  for (std::size_t r = 0; r < c.size(); ++r)
    if (r == 0 || segment[r] != segment[r - 1])
      runs.emplace_back(r, r + 1);
    else
      runs.back().second = r + 1;
  auto run_direction = [&](const std::pair<std::size_t, std::size_t>& run) {
    Vec3 sum = Vec3::Zero();
    for (std::size_t r = run.first; r < run.second; ++r)
      sum += normal[r].dot(along) >= 0 ? normal[r] : -normal[r];
    return sum.normalized();
  };
  double chain = 0.0;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    chain += (c[runs[k].second - 1] - c[runs[k].first]).norm();
    if (k + 1 == runs.size()) break;
    const auto& a = runs[k];
    const auto& b = runs[k + 1];
    const std::size_t before = a.second - 1, after = b.first;
    const double chord = (c[after] - c[before]).norm();
    const int joint = segment[after];  // the joint that starts the later segment
    if (segment[after] != segment[before] + 1) {
      chain += chord;  // several joints in the gap: no single bend to rebuild
      continue;
    }
    const Vec3 u = run_direction(a), v = run_direction(b);
    const double cos_bend =
        std::cos(std::min(std::acos(std::clamp(u.dot(v), -1.0, 1.0)), 0.5 * kPi));
    const double rho =
        (phi[after] - joint_phi[joint]) / std::max(joint_phi[joint] - phi[before], 1e-9);
    chain += chord * (1.0 + rho) / std::sqrt(1.0 + rho * rho + 2.0 * rho * cos_bend);
  }
  return chain;
}

}  // namespace

std::vector<LimbMeasure> measure_limbs(const LimbSampling& sampling, const SurfaceMesh& mesh) {
  if (mesh.num_vertices() != sampling.num_vertices)
    throw InvalidInput("measure_limbs: the mesh has " + std::to_string(mesh.num_vertices()) +
                       " vertices, the sampled input " + std::to_string(sampling.num_vertices) +
                       "; measure a mesh with the input's vertex ids");
  GeodesicSolver solver(mesh);
  std::vector<LimbMeasure> out;
  for (const LimbSample& ls : sampling.limbs) {
    LimbMeasure m;
    m.limb_id = ls.limb_id;
    m.geodesic_length = solver.distance(ls.root, ls.tip);
    std::vector<Vec3> centroids, normals;
    std::vector<int> segment;
    std::vector<double> phi;
    double radius_sum = 0.0;
    for (std::size_t r = 0; r < ls.rings.size(); ++r) {
      if (!ls.ring_for_length[r]) continue;
      const RingShape shape = ring_shape(mesh.V, ls.rings[r]);
      if (ls.ring_for_thickness[r]) radius_sum += shape.radius, ++m.rings_used;
      centroids.push_back(shape.centroid);
      normals.push_back(shape.normal);
      segment.push_back(ls.ring_segment[r]);
      phi.push_back(ls.ring_phi[r]);
    }
    m.length_rings = static_cast<int>(centroids.size());
    // The chain spans phi.back() - phi.front() of the visible axis (the same share on both
    // limbs of a pair); scaled up, it estimates the whole visible axis.
    if (centroids.size() >= 2)
      m.length = centroid_chain(centroids, normals, segment, phi, ls.joint_phi) /
                 (phi.back() - phi.front());
    m.thickness = m.rings_used > 0 ? radius_sum / m.rings_used : 0.0;
    out.push_back(m);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Face checks
// ---------------------------------------------------------------------------------------------

namespace {

struct FaceGeometry {
  Vec3 normal = Vec3::Zero();  // unit, or zero when degenerate
  bool degenerate = false;
};

FaceGeometry face_geometry(const SurfaceMesh& m, int f, double min_area, double min_angle_rad) {
  const Vec3 p[3] = {m.V.row(m.F(f, 0)).transpose(), m.V.row(m.F(f, 1)).transpose(),
                     m.V.row(m.F(f, 2)).transpose()};
  const Vec3 n = (p[1] - p[0]).cross(p[2] - p[0]);
  FaceGeometry g;
  const double area = 0.5 * n.norm();
  g.degenerate = !(area > min_area);
  for (int c = 0; c < 3 && !g.degenerate; ++c) {
    const Vec3 u = p[(c + 1) % 3] - p[c], v = p[(c + 2) % 3] - p[c];
    g.degenerate = std::atan2(u.cross(v).norm(), u.dot(v)) < min_angle_rad;
  }
  if (!g.degenerate) g.normal = n.normalized();
  return g;
}

void check_faces(const SurfaceMesh& m, const char* which) {
  for (int f = 0; f < m.num_faces(); ++f)
    for (int c = 0; c < 3; ++c)
      if (m.F(f, c) < 0 || m.F(f, c) >= m.num_vertices())
        throw InvalidInput(std::string("compare_faces: ") + which + " face " + std::to_string(f) +
                           " has an index outside [0, " + std::to_string(m.num_vertices()) + ")");
}

}  // namespace

DeformationCheck compare_faces(const SurfaceMesh& before, const SurfaceMesh& after,
                               const DeformationCheckOptions& o) {
  if (before.num_vertices() != after.num_vertices() || before.num_faces() != after.num_faces())
    throw InvalidInput("compare_faces: before has " + std::to_string(before.num_vertices()) +
                       " vertices / " + std::to_string(before.num_faces()) + " faces, after " +
                       std::to_string(after.num_vertices()) + " / " +
                       std::to_string(after.num_faces()) + "; a deformation keeps both");
  check_faces(before, "before");
  check_faces(after, "after");
  DeformationCheck c;
  c.faces = after.num_faces();
  const double angle = o.min_angle_deg * kPi / 180.0;
  const double d_before = bounding_box_diagonal(before.V), d_after = bounding_box_diagonal(after.V);
  double dot_sum = 0.0;
  int compared = 0;
  for (int f = 0; f < c.faces; ++f) {
    const FaceGeometry gb =
        face_geometry(before, f, o.degenerate_relative_area * d_before * d_before, angle);
    const FaceGeometry ga =
        face_geometry(after, f, o.degenerate_relative_area * d_after * d_after, angle);
    c.degenerate_before += gb.degenerate;
    c.degenerate += ga.degenerate;
    c.new_degenerate += ga.degenerate && !gb.degenerate;
    if (gb.degenerate || ga.degenerate) continue;
    const double dot = gb.normal.dot(ga.normal);
    c.flipped += dot < o.flip_dot;
    c.min_normal_dot = std::min(c.min_normal_dot, dot);
    dot_sum += dot;
    ++compared;
  }
  c.mean_normal_dot = compared > 0 ? dot_sum / compared : 1.0;
  c.after_check = check_mesh(after);
  c.closed_manifold = c.after_check.closed && c.after_check.manifold;
  return c;
}

}  // namespace skelsym::test
