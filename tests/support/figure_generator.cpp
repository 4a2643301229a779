// Articulated test figures: a stick skeleton (spine + limb polylines) with random but moderate
// poses, turned into an implicit smooth union of tapered tubes and meshed by marching
// tetrahedra. See docs/figure_generator.md.
#include "support/figure_generator.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <random>
#include <string>
#include <unordered_map>

#include "skelsym/core/exceptions.h"
#include "skelsym/core/stopwatch.h"

#include <Eigen/Geometry>

namespace skelsym::test {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Uniform numbers from the raw 32-bit output of std::mt19937, which the standard fixes
// bit for bit; std::uniform_real_distribution is implementation-defined.
class Rng {
 public:
  explicit Rng(std::uint32_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 8) * (1.0 / 16777216.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::mt19937 engine_;
};

// A tube: a polyline with a radius linear in arc length from r0 to r1; round end caps.
struct Tube {
  std::vector<Vec3> points;
  std::vector<double> radii;  // per point
};

Tube make_tube(const std::vector<Vec3>& points, double r0, double r1) {
  Tube t;
  t.points = points;
  double total = 0.0;
  std::vector<double> arc(points.size(), 0.0);
  for (std::size_t i = 1; i < points.size(); ++i) arc[i] = total += (points[i] - points[i - 1]).norm();
  for (std::size_t i = 0; i < points.size(); ++i)
    t.radii.push_back(total > 0 ? r0 + (r1 - r0) * arc[i] / total : r0);
  return t;
}

// Approximate signed distance to a tapered tube (exact for constant radius): distance to the
// axis at the orthogonal projection minus the radius there. Negative inside.
double tube_distance(const Tube& t, const Vec3& p) {
  double best = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i + 1 < t.points.size(); ++i) {
    const Vec3& a = t.points[i];
    const Vec3 ab = t.points[i + 1] - a;
    const double len2 = ab.squaredNorm();
    const double s = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const double r = t.radii[i] + s * (t.radii[i + 1] - t.radii[i]);
    best = std::min(best, (p - a - s * ab).norm() - r);
  }
  return best;
}

// Polynomial smooth minimum (Quilez): equals min(a, b) when |a - b| >= k.
double smooth_min(double a, double b, double k) {
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - h * h * k * 0.25;
}

Vec3 mirror(const Vec3& v) { return {-v.x(), v.y(), v.z()}; }

// `d` turned by `max_angle` × U[0,1] towards a uniformly random perpendicular direction.
Vec3 perturb(const Vec3& d, double max_angle, Rng& rng) {
  const double theta = max_angle * rng.uniform();
  const double phi = 2.0 * kPi * rng.uniform();
  const Vec3 helper = std::abs(d.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 e1 = d.cross(helper).normalized();
  const Vec3 e2 = d.cross(e1);
  const Vec3 w = std::cos(phi) * e1 + std::sin(phi) * e2;
  return (std::cos(theta) * d + std::sin(theta) * w).normalized();
}

// The design of one limb before posing, for the left side (x > 0) or unpaired.
struct LimbDesign {
  int role_pair = -1;  // pair index, -1 for head/tail
  LimbKind kind = LimbKind::Paired;
  double s = 0.0;                   // attachment, spine arc-length fraction
  Vec3 girdle = Vec3::Zero();       // offset of the first joint from the attachment point
  std::vector<Vec3> rest;           // rest direction of each posed segment
  std::vector<double> lengths;      // posed segment lengths
  double r0 = 0.0, r1 = 0.0;        // base and tip radius
};

LimbDesign design(LimbKind kind, Vec3 girdle, double s, std::vector<Vec3> rest,
                  std::vector<double> lengths, double r0, double r1) {
  LimbDesign d;
  d.kind = kind;
  d.girdle = girdle;
  d.s = s;
  for (Vec3& v : rest) v.normalize();
  d.rest = std::move(rest);
  d.lengths = std::move(lengths);
  d.r0 = r0;
  d.r1 = r1;
  return d;
}

struct BodyPlan {
  std::vector<Vec3> spine_rest;  // straight spine from front/top to back/bottom
  double r_front = 0.1, r_back = 0.09;
  Vec3 bend_dir = Vec3::UnitY();  // sagittal direction of the random arch
  std::vector<LimbDesign> pairs;  // one design per pair (left side)
  LimbDesign head, tail;
};

BodyPlan plan_body(bool upright, int n_pairs) {
  BodyPlan b;
  if (upright) {
    b.spine_rest = {{0, 0, 0.8}, {0, 0, 0.45}};
    b.r_front = 0.10;
    b.r_back = 0.09;
    b.bend_dir = Vec3::UnitY();
    const LimbDesign roles[4] = {
        design(LimbKind::Paired, {0.12, 0, -0.02}, 0.08, {{1, 0, -0.8}, {1, 0.15, -1.1}},
               {0.22, 0.20}, 0.042, 0.032),  // arms
        design(LimbKind::Paired, {0.07, 0, -0.04}, 1.0, {{0.15, 0, -1}, {0.1, 0.1, -1}},
               {0.23, 0.22}, 0.052, 0.040),  // legs
        design(LimbKind::Paired, {0.05, -0.07, 0.0}, 0.35, {{0.6, -0.8, 0.6}, {1, -0.4, 0.4}},
               {0.17, 0.15}, 0.036, 0.030),  // wings on the back
        design(LimbKind::Paired, {0.08, 0.03, 0.0}, 0.75, {{0.7, 1, -0.1}, {0.5, 1, 0.1}},
               {0.17, 0.15}, 0.036, 0.030),  // a middle pair
    };
    for (int p = 0; p < n_pairs; ++p) b.pairs.push_back(roles[p]);
    b.head = design(LimbKind::Head, Vec3::Zero(), 0.0, {{0, 0, 1}, {0, 0.1, 1}}, {0.13, 0.10},
                    0.045, 0.075);
    b.tail = design(LimbKind::Tail, Vec3::Zero(), 1.0, {{0, -0.8, -0.5}, {0, -1, 0.1}},
                    {0.15, 0.15}, 0.040, 0.035);
  } else if (n_pairs <= 2) {  // quadruped
    b.spine_rest = {{0, 0.35, 0.55}, {0, -0.35, 0.55}};
    b.r_front = 0.10;
    b.r_back = 0.09;
    b.bend_dir = Vec3::UnitZ();
    const std::vector<double> at = n_pairs == 1 ? std::vector<double>{0.5} : std::vector<double>{0.1, 0.9};
    for (int p = 0; p < n_pairs; ++p)
      b.pairs.push_back(design(LimbKind::Paired, {0.06, 0, -0.05}, at[p],
                               {{0.12, 0.05, -1}, {0.08, -0.2, -1}, {0.05, 0.3, -1}},
                               {0.18, 0.17, 0.12}, 0.045, 0.035));
    b.head = design(LimbKind::Head, Vec3::Zero(), 0.0, {{0, 0.7, 0.7}, {0, 1, 0.2}}, {0.12, 0.12},
                    0.05, 0.07);
    b.tail = design(LimbKind::Tail, Vec3::Zero(), 1.0, {{0, -1, 0.3}, {0, -1, 0.6}}, {0.15, 0.15},
                    0.040, 0.035);
  } else {  // insect
    b.spine_rest = {{0, 0.30, 0.35}, {0, -0.30, 0.35}};
    b.r_front = 0.08;
    b.r_back = 0.085;
    b.bend_dir = Vec3::UnitZ();
    for (int p = 0; p < n_pairs; ++p) {
      const double s = 0.15 + 0.7 * p / (n_pairs - 1);
      const double yaw = 0.8 * (0.5 - s);
      b.pairs.push_back(design(LimbKind::Paired, {0.06, 0, -0.02}, s,
                               {{1, yaw, 0.4}, {0.5, yaw, -1}, {0.2, 0.5 * yaw, -1}},
                               {0.16, 0.20, 0.10}, 0.032, 0.027));
    }
    b.head = design(LimbKind::Head, Vec3::Zero(), 0.0, {{0, 0.7, 0.7}, {0, 1, 0.2}}, {0.10, 0.10},
                    0.05, 0.06);
    b.tail = design(LimbKind::Tail, Vec3::Zero(), 1.0, {{0, -1, 0.3}, {0, -1, 0.6}}, {0.15, 0.15},
                    0.035, 0.030);
  }
  return b;
}

// Point and radius of the spine at arc-length fraction s.
struct SpinePoint {
  Vec3 p;
  double r;
};
SpinePoint spine_at(const Tube& spine, double s) {
  std::vector<double> arc(spine.points.size(), 0.0);
  for (std::size_t i = 1; i < arc.size(); ++i)
    arc[i] = arc[i - 1] + (spine.points[i] - spine.points[i - 1]).norm();
  const double target = std::clamp(s, 0.0, 1.0) * arc.back();
  for (std::size_t i = 0; i + 1 < arc.size(); ++i)
    if (target <= arc[i + 1] || i + 2 == arc.size()) {
      const double seg = arc[i + 1] - arc[i];
      const double u = seg > 0 ? std::clamp((target - arc[i]) / seg, 0.0, 1.0) : 0.0;
      return {spine.points[i] + u * (spine.points[i + 1] - spine.points[i]),
              spine.radii[i] + u * (spine.radii[i + 1] - spine.radii[i])};
    }
  return {spine.points.front(), spine.radii.front()};
}

// Samples of a limb's axis beyond the point where it has left the body's blend zone.
struct FreeSamples {
  std::vector<Vec3> p;
  std::vector<double> r;
  double k = 0.0;
};

// Whether a posed limb keeps clear of the limbs accepted so far and, if it is paired
// (side = ±1), leaves the body cleanly, does not come back to it and stays on its side of the
// plane x = 0. Head and tail (side = 0) continue the body, so only their outer half counts.
// Fills `free` with the samples that other limbs must keep clear of.
bool limb_is_clear(const Tube& limb, double k, double side, const Tube& spine,
                   const std::vector<FreeSamples>& others, FreeSamples& free) {
  constexpr double step = 0.01;
  free = FreeSamples{};
  free.k = k;
  bool outside = false;
  double length = 0.0, done = 0.0;  // total and before segment i
  for (std::size_t i = 0; i + 1 < limb.points.size(); ++i) length += (limb.points[i + 1] - limb.points[i]).norm();
  for (std::size_t i = 0; i + 1 < limb.points.size(); ++i) {
    const Vec3 a = limb.points[i], b = limb.points[i + 1];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
    for (int j = 0; j <= n; ++j) {
      if (j == n && i + 2 < limb.points.size()) continue;  // next segment starts here
      const double u = static_cast<double>(j) / n;
      const Vec3 p = a + u * (b - a);
      const double r = limb.radii[i] + u * (limb.radii[i + 1] - limb.radii[i]);
      const double arc = done + u * (b - a).norm();
      const double gap = tube_distance(spine, p) - r;
      if (!outside && (side == 0.0 ? arc >= 0.5 * length : gap >= k)) outside = true;
      if (!outside) continue;
      if (side != 0.0 && gap < 0.8 * k) return false;  // came back to the body
      if (side * p.x() < side * side * r) return false;  // crossed the mirror plane
      for (const FreeSamples& o : others)
        for (std::size_t q = 0; q < o.p.size(); ++q)
          if ((p - o.p[q]).norm() - r - o.r[q] < std::max(k, o.k) + step) return false;
      free.p.push_back(p);
      free.r.push_back(r);
    }
    done += (b - a).norm();
  }
  return outside;
}

// A regular grid of field values, x fastest.
struct Grid {
  int nx = 0, ny = 0, nz = 0;
  Vec3 origin = Vec3::Zero();
  double h = 1.0;
  std::vector<double> v;
  [[nodiscard]] std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * ny + j) * nx + i;
  }
  [[nodiscard]] Vec3 point(int i, int j, int k) const { return origin + h * Vec3(i, j, k); }
};

// Calls update(value, point) for every grid point inside the tubes' common bounding box, plus
// the blend radius k and a margin: outside it each tube is farther than k, so blending it in
// would change nothing there.
template <typename Update>
void update_near(Grid& g, std::initializer_list<const Tube*> tubes, double k, Update update) {
  const Tube& first = **tubes.begin();
  Vec3 lo = first.points.front(), hi = first.points.front();
  double rmax = 0.0;
  for (const Tube* t : tubes)
    for (std::size_t i = 0; i < t->points.size(); ++i) {
      lo = lo.cwiseMin(t->points[i]);
      hi = hi.cwiseMax(t->points[i]);
      rmax = std::max(rmax, t->radii[i]);
    }
  const double pad = rmax + k + 3.0 * g.h;
  int i0[3], i1[3];
  const int n[3] = {g.nx, g.ny, g.nz};
  for (int a = 0; a < 3; ++a) {
    i0[a] = std::max(0, static_cast<int>(std::floor((lo(a) - pad - g.origin(a)) / g.h)));
    i1[a] = std::min(n[a] - 1, static_cast<int>(std::ceil((hi(a) + pad - g.origin(a)) / g.h)));
  }
  for (int kz = i0[2]; kz <= i1[2]; ++kz)
    for (int jy = i0[1]; jy <= i1[1]; ++jy)
      for (int ix = i0[0]; ix <= i1[0]; ++ix) update(g.v[g.index(ix, jy, kz)], g.point(ix, jy, kz));
}

// Combines a tube into the field (plain minimum or smooth union).
void add_tube(Grid& g, const Tube& t, double k, bool plain_min) {
  update_near(g, {&t}, k, [&](double& value, const Vec3& p) {
    const double d = tube_distance(t, p);
    value = plain_min ? std::min(value, d) : smooth_min(value, d, k);
  });
}

// Blends two tubes into the field as one, smooth_min(value, smooth_min(d_a, d_b)): unlike
// two add_tube calls in a row it does not depend on which of the two comes first, so a pair
// of mirror-image tubes gives a mirror-symmetric field (smooth_min is commutative, not
// associative).
void add_tube_pair(Grid& g, const Tube& a, const Tube& b, double k) {
  update_near(g, {&a, &b}, k, [&](double& value, const Vec3& p) {
    value = smooth_min(value, smooth_min(tube_distance(a, p), tube_distance(b, p), k), k);
  });
}

int permutation_parity(const int p[4]) {
  int inversions = 0;
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b) inversions += p[a] > p[b];
  return inversions & 1;
}

// Zero level set of the grid by marching tetrahedra: each cube is split into the 6 Kuhn
// tetrahedra around its main diagonal (the same split in every cube, so neighbours share
// faces), crossing points are shared per grid edge, and triangles are oriented from the
// negative (inside) towards the positive side. No grid value may be exactly zero.
//
// With `mirror_x_below` set, cubes whose far x face lies at or below it take the mirror image
// of that split (x flipped, two corners swapped to keep the orientation). Both splits cut a
// face normal to x along the same diagonal, so the two halves still share their faces.
SurfaceMesh marching_tetrahedra(const Grid& g, const double* mirror_x_below = nullptr) {
  std::vector<Vec3> verts;
  std::vector<std::array<int, 3>> faces;
  std::unordered_map<std::uint64_t, int> edge_vertex;
  edge_vertex.reserve(1 << 16);

  // Kuhn tetrahedra, corner c = dx + 2 dy + 4 dz; positively oriented (odd axis orders swap
  // the middle corners).
  int tets[6][4];
  {
    const int orders[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {1, 0, 2}, {2, 1, 0}};
    for (int t = 0; t < 6; ++t) {
      const int a = 1 << orders[t][0], b = a | (1 << orders[t][1]);
      tets[t][0] = 0;
      tets[t][1] = t < 3 ? a : b;
      tets[t][2] = t < 3 ? b : a;
      tets[t][3] = 7;
    }
  }
  // Even permutations (i, j, k, l) of (0, 1, 2, 3) starting with each i: face (j, k, l) of a
  // positive tetrahedron then faces away from corner i.
  const int lone_perm[4][4] = {{0, 1, 2, 3}, {1, 0, 3, 2}, {2, 0, 1, 3}, {3, 0, 2, 1}};

  std::size_t gid[8];
  double val[8];
  Vec3 pos[8];
  auto vertex_on = [&](int a, int b) {
    const std::size_t ga = gid[a], gb = gid[b];
    const std::uint64_t key = (static_cast<std::uint64_t>(std::min(ga, gb)) << 32) |
                              static_cast<std::uint64_t>(std::max(ga, gb));
    const auto it = edge_vertex.find(key);
    if (it != edge_vertex.end()) return it->second;
    // Kept off the grid corners so that no triangle degenerates.
    const double t = std::clamp(val[a] / (val[a] - val[b]), 1e-3, 1.0 - 1e-3);
    verts.push_back(pos[a] + t * (pos[b] - pos[a]));
    const int id = static_cast<int>(verts.size()) - 1;
    edge_vertex.emplace(key, id);
    return id;
  };

  for (int kz = 0; kz + 1 < g.nz; ++kz)
    for (int jy = 0; jy + 1 < g.ny; ++jy)
      for (int ix = 0; ix + 1 < g.nx; ++ix) {
        int negatives = 0;
        for (int c = 0; c < 8; ++c) {
          const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
          gid[c] = g.index(ix + dx, jy + dy, kz + dz);
          val[c] = g.v[gid[c]];
          negatives += val[c] < 0;
        }
        if (negatives == 0 || negatives == 8) continue;
        for (int c = 0; c < 8; ++c) pos[c] = g.point(ix + (c & 1), jy + ((c >> 1) & 1), kz + ((c >> 2) & 1));
        const bool mirrored = mirror_x_below != nullptr && pos[1].x() <= *mirror_x_below;
        for (const auto& kuhn : tets) {
          int tet[4] = {kuhn[0], kuhn[1], kuhn[2], kuhn[3]};
          if (mirrored) {
            for (int& c : tet) c ^= 1;
            std::swap(tet[1], tet[2]);
          }
          int inside[4], outside[4], ni = 0, no = 0;
          for (int q = 0; q < 4; ++q) (val[tet[q]] < 0 ? inside[ni++] : outside[no++]) = q;
          if (ni == 0 || ni == 4) continue;
          if (ni == 1 || ni == 3) {
            const int lone = ni == 1 ? inside[0] : outside[0];
            const int* p = lone_perm[lone];
            int a = vertex_on(tet[p[0]], tet[p[1]]);
            const int b = vertex_on(tet[p[0]], tet[p[2]]);
            int c = vertex_on(tet[p[0]], tet[p[3]]);
            if (ni == 3) std::swap(a, c);  // the lone corner is outside: face towards it
            faces.push_back({a, b, c});
          } else {
            int p[4] = {inside[0], inside[1], outside[0], outside[1]};
            if (permutation_parity(p)) std::swap(p[2], p[3]);
            const int q_ik = vertex_on(tet[p[0]], tet[p[2]]);
            const int q_il = vertex_on(tet[p[0]], tet[p[3]]);
            const int q_jl = vertex_on(tet[p[1]], tet[p[3]]);
            const int q_jk = vertex_on(tet[p[1]], tet[p[2]]);
            // Quad (ik, il, jl, jk) faces outwards; split along its shorter diagonal.
            if ((verts[q_ik] - verts[q_jl]).squaredNorm() <= (verts[q_il] - verts[q_jk]).squaredNorm()) {
              faces.push_back({q_ik, q_il, q_jl});
              faces.push_back({q_ik, q_jl, q_jk});
            } else {
              faces.push_back({q_ik, q_il, q_jk});
              faces.push_back({q_il, q_jl, q_jk});
            }
          }
        }
      }

  SurfaceMesh m;
  m.V.resize(static_cast<Eigen::Index>(verts.size()), 3);
  for (std::size_t i = 0; i < verts.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = verts[i].transpose();
  m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t i = 0; i < faces.size(); ++i)
    m.F.row(static_cast<Eigen::Index>(i)) << faces[i][0], faces[i][1], faces[i][2];
  return m;
}

double polyline_length(const std::vector<Vec3>& p) {
  double l = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
  return l;
}

}  // namespace

const Limb* Figure::limb(int id) const {
  for (const Limb& l : limbs)
    if (l.id == id) return &l;
  return nullptr;
}

Figure make_figure(const FigureOptions& o) {
  const Stopwatch clock;
  if (o.limb_pairs < 1 || o.limb_pairs > 4)
    throw InvalidInput("make_figure: limb_pairs = " + std::to_string(o.limb_pairs) +
                       "; it must be 1..4");
  if (!(o.voxel > 0.0 && o.voxel <= 0.1))
    throw InvalidInput("make_figure: voxel must be in (0, 0.1] (fraction of the figure size)");
  if (!(o.length_asymmetry > -1.0) || !(o.thickness_asymmetry > -1.0))
    throw InvalidInput("make_figure: asymmetries must be > -1");
  if (!(o.blend > 0.0)) throw InvalidInput("make_figure: blend must be positive");
  const int n_ids = 2 * o.limb_pairs + 2;
  for (const int id : o.remove_limbs)
    if (id < 0 || id >= n_ids || (id == n_ids - 2 && !o.head) || (id == n_ids - 1 && !o.tail))
      throw InvalidInput("make_figure: remove_limbs has id " + std::to_string(id) +
                         ", which this figure does not have");

  const bool upright = o.posture == Posture::Upright ||
                       (o.posture == Posture::Auto && o.limb_pairs <= 2 && !o.tail);
  const BodyPlan plan = plan_body(upright, o.limb_pairs);
  Rng rng(o.seed);
  const double pose = o.pose_angle_deg * kPi / 180.0;

  // Spine: a straight axis with a gentle random arch in the mirror plane.
  Figure fig;
  {
    const Vec3 a = plan.spine_rest[0], b = plan.spine_rest[1];
    const double arch = rng.uniform(-0.04, 0.04);
    constexpr int n = 5;
    for (int i = 0; i < n; ++i) {
      const double u = static_cast<double>(i) / (n - 1);
      fig.spine.push_back(a + u * (b - a) + arch * std::sin(kPi * u) * plan.bend_dir);
      fig.spine_radius.push_back(plan.r_front + u * (plan.r_back - plan.r_front));
    }
  }
  Tube spine;
  spine.points = fig.spine;
  spine.radii = fig.spine_radius;

  // Limbs in id order; every random number is drawn whether or not the limb is removed, so
  // removing one leaves the others unchanged.
  struct Posed {
    Limb limb;
    double k = 0.0;
    bool present = true;
  };
  std::vector<Posed> posed;
  std::vector<FreeSamples> accepted;
  auto pose_limb = [&](const LimbDesign& d, int id, bool left, int partner, double length_scale,
                       double radius_scale, double stagger, double max_angle) {
    Posed out;
    Limb& l = out.limb;
    l.id = id;
    l.kind = d.kind;
    l.left = left;
    l.pair = partner;
    l.radius_base = d.r0 * radius_scale;
    l.radius_tip = d.r1 * radius_scale;
    out.k = o.blend * l.radius_base;
    const double s = std::clamp(d.s + stagger, 0.0, 1.0);
    const Vec3 attach = spine_at(spine, s).p;
    const Vec3 girdle = left || d.kind != LimbKind::Paired ? d.girdle : mirror(d.girdle);
    constexpr int tries = 40;
    FreeSamples free;
    for (int t = 0; t <= tries; ++t) {
      const double angle = max_angle * (1.0 - static_cast<double>(t) / tries);
      l.joints = {attach};
      if (d.girdle.norm() > 0) l.joints.push_back(attach + length_scale * girdle);
      for (std::size_t seg = 0; seg < d.rest.size(); ++seg) {
        const Vec3 rest = left || d.kind != LimbKind::Paired ? d.rest[seg] : mirror(d.rest[seg]);
        l.joints.push_back(l.joints.back() + d.lengths[seg] * length_scale * perturb(rest, angle, rng));
      }
      const double side = d.kind == LimbKind::Paired ? (left ? 1.0 : -1.0) : 0.0;
      if (limb_is_clear(make_tube(l.joints, l.radius_base, l.radius_tip), out.k, side, spine, accepted,
                        free))
        break;
      if (t == tries) {
        ++fig.pose_failures;
        break;
      }
      ++fig.pose_resamples;
    }
    accepted.push_back(free);
    l.tip = l.joints.back();
    l.length = polyline_length(l.joints);
    out.present = std::find(o.remove_limbs.begin(), o.remove_limbs.end(), id) == o.remove_limbs.end();
    posed.push_back(out);
  };

  const double max_stagger = o.joint_stagger;
  for (int p = 0; p < o.limb_pairs; ++p) {
    const LimbDesign& d = plan.pairs[static_cast<std::size_t>(p)];
    const double scale = rng.uniform(0.9, 1.1);
    double la = o.length_asymmetry, ta = o.thickness_asymmetry;
    const double u_la = rng.uniform(), u_ta = rng.uniform();
    if (o.random_asymmetry) la *= u_la, ta *= u_ta;
    const double st_left = max_stagger * rng.uniform(-1.0, 1.0);
    const double st_right = max_stagger * rng.uniform(-1.0, 1.0);
    pose_limb(d, 2 * p, true, 2 * p + 1, scale, 1.0, st_left, pose);
    pose_limb(d, 2 * p + 1, false, 2 * p, scale * (1.0 + la), 1.0 + ta, st_right, pose);
  }
  if (o.head) pose_limb(plan.head, n_ids - 2, false, -1, rng.uniform(0.9, 1.1), 1.0, 0.0, 0.5 * pose);
  if (o.tail) pose_limb(plan.tail, n_ids - 1, false, -1, rng.uniform(0.9, 1.1), 1.0, 0.0, 0.5 * pose);

  // Ground truth of the present limbs.
  for (const Posed& p : posed)
    if (p.present) fig.limbs.push_back(p.limb);
  for (Limb& l : fig.limbs)
    if (l.pair >= 0 && !fig.limb(l.pair)) l.pair = -1;
  for (const Limb& l : fig.limbs) {
    if (l.pair >= 0 && l.left) fig.pairs.push_back({l.id, l.pair});
    fig.end_points.push_back(l.tip);
  }
  // A spine end is bare (its own skeleton end) when no present limb attaches within a body
  // radius of it.
  for (const bool front : {true, false}) {
    const double end_radius = front ? fig.spine_radius.front() : fig.spine_radius.back();
    bool covered = false;
    for (const Limb& l : fig.limbs) {
      const Vec3& end = front ? fig.spine.front() : fig.spine.back();
      covered = covered || (l.joints.front() - end).norm() <= end_radius + 1e-9;
    }
    if (!covered) fig.end_points.push_back(front ? fig.spine.front() : fig.spine.back());
  }

  // Implicit model on a grid: spine, then each limb blended in.
  std::vector<std::pair<Tube, double>> tubes;
  std::vector<const Limb*> tube_limb;  // the limb of each of the first tubes (claws have none)
  for (const Posed& p : posed)
    if (p.present) {
      tubes.emplace_back(make_tube(p.limb.joints, p.limb.radius_base, p.limb.radius_tip), p.k);
      tube_limb.push_back(&p.limb);
    }
  // Claws: no random draws, so the rest of the figure is unchanged.
  for (const int id : o.claw_limbs) {
    const Limb* l = fig.limb(id);
    if (l == nullptr)
      throw InvalidInput("make_figure: claw_limbs has id " + std::to_string(id) + ", which is not a present limb");
    const std::size_t n = l->joints.size();
    const Vec3 a = l->joints[n - 2], b = l->joints[n - 1];
    const Vec3 d = (b - a).normalized();
    const Vec3 out_x(l->left ? 1.0 : -1.0, 0.0, 0.0);
    Vec3 c = out_x - out_x.dot(d) * d;
    if (c.norm() < 0.3) c = Vec3::UnitY() - Vec3::UnitY().dot(d) * d;
    c.normalize();
    const Vec3 root = 0.5 * (a + b);
    const double t = polyline_length({l->joints.begin(), l->joints.end() - 1}) + 0.5 * (b - a).norm();
    const double r_root = l->radius_base + (l->radius_tip - l->radius_base) * t / l->length;
    const Vec3 tip = root + 0.6 * (b - a).norm() * c;
    tubes.emplace_back(make_tube({root, tip}, 0.6 * r_root, 0.5 * r_root), o.blend * 0.6 * r_root);
    fig.claw_tips.push_back(tip);
    fig.end_points.push_back(tip);
  }
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max()), hi = -lo;
  auto grow = [&](const Tube& t) {
    for (std::size_t i = 0; i < t.points.size(); ++i) {
      lo = lo.cwiseMin(t.points[i] - Vec3::Constant(t.radii[i]));
      hi = hi.cwiseMax(t.points[i] + Vec3::Constant(t.radii[i]));
    }
  };
  grow(spine);
  for (const auto& t : tubes) grow(t.first);
  fig.size = (hi - lo).maxCoeff();
  Grid g;
  g.h = fig.voxel = o.voxel * fig.size;
  const double pad = 3.0 * g.h;
  g.origin = lo - Vec3::Constant(pad);
  if (o.mirror_symmetric_grid) {
    // x = 0 on a grid plane, and as many cells on each side as either needs.
    const int half = static_cast<int>(std::ceil((std::max(-lo.x(), hi.x()) + pad) / g.h));
    g.origin.x() = -half * g.h;
    hi.x() = half * g.h - pad;
  }
  // (The plain grid's expression, kept so that its figures stay the same to the bit.)
  const Vec3 extent = o.mirror_symmetric_grid ? Vec3(hi - g.origin + Vec3::Constant(pad))
                                              : Vec3(hi - lo + Vec3::Constant(2.0 * pad));
  g.nx = static_cast<int>(std::ceil(extent.x() / g.h)) + 1;
  g.ny = static_cast<int>(std::ceil(extent.y() / g.h)) + 1;
  g.nz = static_cast<int>(std::ceil(extent.z() / g.h)) + 1;
  g.v.assign(static_cast<std::size_t>(g.nx) * g.ny * g.nz, 10.0 * fig.size);
  add_tube(g, spine, 0.0, true);
  if (!o.mirror_symmetric_grid) {
    for (const auto& t : tubes) add_tube(g, t.first, t.second, false);
  } else {
    // Partner tubes with the same blend radius go in together (add_tube_pair), so that a
    // figure with no asymmetry gets a mirror-symmetric field.
    std::vector<char> done(tubes.size(), 0);
    for (std::size_t i = 0; i < tubes.size(); ++i) {
      if (done[i]) continue;
      std::size_t partner = tubes.size();
      if (i < tube_limb.size())  // a limb's tube, not a claw's
        for (std::size_t j = i + 1; j < tube_limb.size() && partner == tubes.size(); ++j)
          if (!done[j] && tube_limb[i]->pair == tube_limb[j]->id &&
              tubes[i].second == tubes[j].second)
            partner = j;
      if (partner < tubes.size()) {
        add_tube_pair(g, tubes[i].first, tubes[partner].first, tubes[i].second);
        done[partner] = 1;
      } else {
        add_tube(g, tubes[i].first, tubes[i].second, false);
      }
      done[i] = 1;
    }
  }
  // Exact zeros would put mesh vertices on grid corners shared by many edges.
  const double nudge = 1e-9 * g.h;
  for (double& v : g.v)
    if (v == 0.0) v = nudge;

  const double mirror_x = 0.5 * g.h;  // cubes up to x = 0, allowing for rounding
  fig.mesh = marching_tetrahedra(g, o.mirror_symmetric_grid ? &mirror_x : nullptr);
  fig.seconds = clock.seconds();
  return fig;
}

std::vector<int> mirror_vertices(const SurfaceMesh& mesh, double tolerance) {
  const int n = mesh.num_vertices();
  std::vector<int> by_x(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) by_x[static_cast<std::size_t>(v)] = v;
  std::sort(by_x.begin(), by_x.end(), [&](int a, int b) { return mesh.V(a, 0) < mesh.V(b, 0); });
  std::vector<int> mirror(static_cast<std::size_t>(n), -1);
  for (int v = 0; v < n; ++v) {
    const double x = -mesh.V(v, 0);
    auto it = std::lower_bound(by_x.begin(), by_x.end(), x - tolerance,
                               [&](int a, double value) { return mesh.V(a, 0) < value; });
    for (; it != by_x.end() && mesh.V(*it, 0) <= x + tolerance; ++it)
      if (std::abs(mesh.V(*it, 1) - mesh.V(v, 1)) <= tolerance &&
          std::abs(mesh.V(*it, 2) - mesh.V(v, 2)) <= tolerance) {
        mirror[static_cast<std::size_t>(v)] = *it;
        break;
      }
  }
  return mirror;
}

FigureOptions human_preset(std::uint32_t seed) {
  FigureOptions o;
  o.seed = seed;
  o.limb_pairs = 2;
  o.head = true;
  o.tail = false;
  o.posture = Posture::Upright;
  o.length_asymmetry = 0.2;
  o.pose_angle_deg = 30.0;
  return o;
}

FigureOptions quadruped_preset(std::uint32_t seed) {
  FigureOptions o = human_preset(seed);
  o.tail = true;
  o.posture = Posture::Horizontal;
  return o;
}

FigureOptions insect_preset(std::uint32_t seed, int limb_pairs) {
  FigureOptions o = human_preset(seed);
  o.limb_pairs = limb_pairs;
  o.posture = Posture::Horizontal;
  o.pose_angle_deg = 20.0;
  return o;
}

}  // namespace skelsym::test
