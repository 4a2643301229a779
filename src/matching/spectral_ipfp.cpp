// Spectral matching (Leordeanu & Hebert 2005) followed by IPFP (Leordeanu et al. 2009), and the
// Frank-Wolfe ascent they share with FGM.
#include <algorithm>
#include <cmath>

#include "detail/solvers.h"

namespace skelsym::detail {

std::vector<double> principal_eigenvector(const CompactProblem& cp, int iterations) {
  // W ≥ 0 with a positive diagonal, so the Perron vector is non-negative and power iteration
  // from the (deterministic) uniform vector cannot oscillate.
  std::vector<double> x(static_cast<std::size_t>(cp.m), 1.0 / std::sqrt(double(cp.m)));
  std::vector<double> y;
  for (int it = 0; it < std::max(1, iterations); ++it) {
    multiply(cp, x, y);
    const double norm = std::sqrt(dot(y, y));
    if (norm <= 0.0) break;
    double change = 0.0;
    for (int a = 0; a < cp.m; ++a) {
      y[a] /= norm;
      change = std::max(change, std::abs(y[a] - x[a]));
    }
    x.swap(y);
    if (change < 1e-10) break;
  }
  double sum = 0.0;
  for (const double v : x) sum += v;
  if (sum > 0.0)
    for (double& v : x) v *= cp.n / sum;
  return x;
}

std::vector<double> uniform_doubly_stochastic(const CompactProblem& cp) {
  const int m = cp.m;
  std::vector<double> x(static_cast<std::size_t>(m), 1.0);
  std::vector<double> rs(static_cast<std::size_t>(cp.n)), cs(static_cast<std::size_t>(cp.n));
  for (int it = 0; it < 100; ++it) {
    std::fill(rs.begin(), rs.end(), 0.0);
    for (int a = 0; a < m; ++a) rs[cp.row[a]] += x[a];
    for (int a = 0; a < m; ++a) x[a] /= rs[cp.row[a]];
    std::fill(cs.begin(), cs.end(), 0.0);
    for (int a = 0; a < m; ++a) cs[cp.col[a]] += x[a];
    double err = 0.0;
    for (const double c : cs) err = std::max(err, std::abs(c - 1.0));
    for (int a = 0; a < m; ++a) x[a] /= cs[cp.col[a]];
    if (err < 1e-9) break;
  }
  return x;
}

namespace {

bool is_involution(const CompactProblem& cp, const std::vector<int>& ids) {
  for (int i = 0; i < cp.n; ++i) {
    const int j = cp.col[ids[i]];
    if (cp.col[ids[j]] != i) return false;
  }
  return true;
}

}  // namespace

bool improves(const CompactProblem& cp, double J, const std::vector<int>& ids, const AscentOutcome& best) {
  if (best.ids.empty()) return true;
  const double tol = 1e-12 * std::max(1.0, std::abs(best.objective));
  if (J > best.objective + tol) return true;
  if (J < best.objective - tol) return false;
  return is_involution(cp, ids) && !is_involution(cp, best.ids);
}

void ascend(const CompactProblem& cp, double mu, const std::vector<double>& d,
            std::vector<double>& x, int max_iterations, double tolerance, CompactLap& lap,
            AscentOutcome& best) {
  const int m = cp.m;
  std::vector<double> Qx, Qb(static_cast<std::size_t>(m)), g(static_cast<std::size_t>(m)),
      b(static_cast<std::size_t>(m));
  std::vector<int> ids;
  auto apply_Q = [&](const std::vector<double>& v, std::vector<double>& out) {
    multiply_edges(cp, v, out);
    if (mu != 0.0)
      for (int a = 0; a < m; ++a) out[a] += mu * d[a] * v[a];
  };
  apply_Q(x, Qx);
  double f = dot(cp.kp, x) + dot(x, Qx);
  best.converged = false;
  for (int it = 0; it < std::max(1, max_iterations); ++it) {
    ++best.iterations;
    for (int a = 0; a < m; ++a) g[a] = cp.kp[a] + 2.0 * Qx[a];  // ∇f
    lap.solve(g, ids);
    std::fill(b.begin(), b.end(), 0.0);
    for (const int a : ids) b[a] = 1.0;
    // b is a permutation: Qb = W₀b is scattered from its n entries (W₀ symmetric) in O(n·deg)
    // instead of a full product, and J(b) = Σ kp + bᵀW₀b falls out of it.
    std::fill(Qb.begin(), Qb.end(), 0.0);
    for (const int a : ids)
      for (int e = cp.adj_begin[a]; e < cp.adj_begin[a + 1]; ++e) Qb[cp.adj[e]] += cp.adj_w[e];
    double J = 0.0, gb = 0.0;
    for (const int a : ids) {
      J += cp.kp[a] + Qb[a];
      gb += g[a];
    }
    if (improves(cp, J, ids, best)) {
      best.objective = J;
      best.ids = ids;
    }
    if (mu != 0.0)
      for (const int a : ids) Qb[a] += mu * d[a];
    double bQb = 0.0;
    for (const int a : ids) bQb += Qb[a];
    // f(x + t(b − x)) = f + t·lin + t²·quad; lin = ∇fᵀ(b − x) ≥ 0 is the Frank-Wolfe gap.
    const double xQb = dot(x, Qb), xQx = dot(x, Qx);
    const double lin = gb - dot(g, x);
    const double quad = bQb - 2.0 * xQb + xQx;
    if (lin <= tolerance * std::max(1.0, std::abs(f))) {
      best.converged = true;
      break;
    }
    double t = 1.0;
    if (quad < 0.0) t = std::min(1.0, -lin / (2.0 * quad));
    for (int a = 0; a < m; ++a) {
      x[a] += t * (b[a] - x[a]);
      Qx[a] += t * (Qb[a] - Qx[a]);
    }
    f += t * lin + t * t * quad;
  }
}

AscentOutcome ipfp(const CompactProblem& cp, std::vector<double> x0, int max_iterations,
                   double tolerance, CompactLap& lap) {
  AscentOutcome out;
  ascend(cp, 0.0, {}, x0, max_iterations, tolerance, lap, out);
  return out;
}

MatchingResult solve_spectral_ipfp(const CompactProblem& cp, const MatcherOptions& options) {
  CompactLap lap(cp);
  // Two deterministic starts: the spectral vector (Leordeanu & Hebert), which can concentrate
  // on a single dominant assignment when W is nearly diagonal, and the uniform doubly
  // stochastic point, whose first LAP is the best linear (node-affinity) assignment.
  AscentOutcome o = ipfp(cp, principal_eigenvector(cp, options.spectral_iterations),
                         options.max_iterations, options.tolerance, lap);
  const AscentOutcome u = ipfp(cp, uniform_doubly_stochastic(cp), options.max_iterations,
                               options.tolerance, lap);
  const int iterations = o.iterations + u.iterations;
  const bool converged = o.converged && u.converged;
  if (improves(cp, u.objective, u.ids, o)) o = u;
  MatchingResult r;
  r.assignment = to_assignment(cp, o.ids);
  r.objective = o.objective;
  r.iterations = iterations;
  r.converged = converged;
  r.solver = "spectral-ipfp";
  return r;
}

}  // namespace skelsym::detail
