// Factorized graph matching, path following (Zhou & De la Torre 2012), directed-edge form.
//
// Reading implemented (docs/matching.md, "FGM"): the node affinity enters linearly,
// J_gm(x) = kpᵀx + xᵀW₀x (W₀: W without its diagonal), and every pairwise entry W(a, b),
// a = (i, i'), b = (j, j'), is the edge affinity K_q of the directed edge pair (i→j, i'→j').
// FGM factorizes K_q = Q₁ᵀQ₂ and relaxes with J_vex = J_gm − ½J_con (concave: the problem at
// α = 0 is convex) and J_cav = J_gm + ½J_con (convex: its maxima are permutations), where
// J_con(X) = Σ_k ‖P_k X‖² + ‖X R_k‖² is constant on permutations. We take the exact entrywise
// factorization (one rank-one term per non-zero of K_q, valid because K_q ≥ 0), for which
// J_con(X) = Σ_(i,j) X_ij² (r_i + c_j), r_i = Σ of W₀ over pairs whose first assignment lies in
// row i, c_j = Σ over pairs whose second assignment lies in column j. J_α = J_gm + (α − ½)J_con.
#include <algorithm>
#include <cmath>

#include "detail/solvers.h"

namespace skelsym::detail {
namespace {

// y = W₀b for a permutation b given as compact ids (W₀ symmetric: scattered from its n entries).
void multiply_vertex(const CompactProblem& cp, const std::vector<int>& ids, std::vector<double>& y) {
  std::fill(y.begin(), y.end(), 0.0);
  for (const int a : ids)
    for (int e = cp.adj_begin[a]; e < cp.adj_begin[a + 1]; ++e) y[cp.adj[e]] += cp.adj_w[e];
}

// Frank-Wolfe with away steps (Guélat & Marcotte 1986; Lacoste-Julien & Jaggi 2015) on
// f(x) = kpᵀx + xᵀ(W₀ + μ diag(d))x over the doubly-stochastic polytope of allowed assignments.
// x is kept as a convex combination of atoms: the start point and the permutations the LAP
// oracle returned. When moving away from the active atom worst for the gradient gains more
// than moving towards the oracle's vertex, it does that instead, so on the concave part of the
// path (α < ½) it does not zigzag as plain Frank-Wolfe does (which hit its iteration cap at
// every concave α). The maximized function and the oracle are the same.
class AwayStepAscent {
 public:
  AwayStepAscent(const CompactProblem& cp, const std::vector<double>& d, std::vector<double> x0)
      : cp_(cp), d_(d), x0_(std::move(x0)) {
    const auto m = static_cast<std::size_t>(cp.m);
    multiply_edges(cp_, x0_, W0x0_);
    x_ = x0_;
    W0x_ = W0x0_;
    atoms_.push_back({{}, 1.0});
    g_.resize(m);
    dv_.resize(m);
    W0s_.resize(m);
    W0v_.resize(m);
    W0d_.resize(m);
  }

  [[nodiscard]] const std::vector<double>& x() const { return x_; }

  void run(double mu, int max_iterations, double tolerance, CompactLap& lap, AscentOutcome& best) {
    const int m = cp_.m;
    double f = 0.0;
    for (int a = 0; a < m; ++a) f += cp_.kp[a] * x_[a] + x_[a] * (W0x_[a] + mu * d_[a] * x_[a]);
    best.converged = false;
    for (int it = 0; it < std::max(1, max_iterations); ++it) {
      ++best.iterations;
      for (int a = 0; a < m; ++a) g_[a] = cp_.kp[a] + 2.0 * (W0x_[a] + mu * d_[a] * x_[a]);
      lap.solve(g_, ids_);
      multiply_vertex(cp_, ids_, W0s_);
      double J = 0.0, gs = 0.0;
      for (const int a : ids_) {
        J += cp_.kp[a] + W0s_[a];
        gs += g_[a];
      }
      if (improves(cp_, J, ids_, best)) {
        best.objective = J;
        best.ids = ids_;
      }
      if (gs - dot(g_, x_) <= tolerance * std::max(1.0, std::abs(f))) {  // Frank-Wolfe gap
        best.converged = true;
        break;
      }
      // Away atom: the active atom of least gradient value (ties: the oldest).
      std::size_t v = 0;
      double gv = 0.0;
      for (std::size_t k = 0; k < atoms_.size(); ++k) {
        const double gk = value(atoms_[k], g_);
        if (k == 0 || gk < gv) v = k, gv = gk;
      }
      const double gx = dot(g_, x_);
      const double fw_gap = gs - gx, away_gap = gx - gv;
      const bool away = away_gap > fw_gap && atoms_[v].weight < 1.0;
      // Direction (dense) and W₀ times it: FW s − x, away x − v.
      if (away) {
        if (atoms_[v].ids.empty()) {
          W0v_ = W0x0_;
          for (int a = 0; a < m; ++a) dv_[a] = x_[a] - x0_[a];
        } else {
          multiply_vertex(cp_, atoms_[v].ids, W0v_);
          dv_ = x_;
          for (const int a : atoms_[v].ids) dv_[a] -= 1.0;
        }
        for (int a = 0; a < m; ++a) W0d_[a] = W0x_[a] - W0v_[a];
      } else {
        for (int a = 0; a < m; ++a) {
          dv_[a] = -x_[a];
          W0d_[a] = W0s_[a] - W0x_[a];
        }
        for (const int a : ids_) dv_[a] += 1.0;
      }
      double gd = 0.0, dQd = 0.0;
      for (int a = 0; a < m; ++a) {
        gd += g_[a] * dv_[a];
        dQd += dv_[a] * (W0d_[a] + mu * d_[a] * dv_[a]);
      }
      const double tmax = away ? atoms_[v].weight / (1.0 - atoms_[v].weight) : 1.0;
      const double t = dQd < 0.0 ? std::min(tmax, -gd / (2.0 * dQd)) : tmax;
      for (int a = 0; a < m; ++a) {
        x_[a] += t * dv_[a];
        W0x_[a] += t * W0d_[a];
      }
      f += t * gd + t * t * dQd;
      if (away) {
        for (auto& atom : atoms_) atom.weight *= 1.0 + t;
        atoms_[v].weight -= t;
        if (t >= tmax) atoms_.erase(atoms_.begin() + static_cast<std::ptrdiff_t>(v));
      } else if (t >= 1.0) {
        atoms_.assign(1, {ids_, 1.0});
      } else {
        for (auto& atom : atoms_) atom.weight *= 1.0 - t;
        add_weight(t);
      }
    }
  }

 private:
  struct Atom {
    std::vector<int> ids;  // compact ids of a permutation; empty: the start point
    double weight;
  };

  double value(const Atom& atom, const std::vector<double>& g) const {
    if (atom.ids.empty()) return dot(g, x0_);
    double s = 0.0;
    for (const int a : atom.ids) s += g[a];
    return s;
  }

  // Adds weight t to the oracle's vertex ids_ (merged with an equal active atom).
  void add_weight(double t) {
    for (auto& atom : atoms_)
      if (atom.ids == ids_) {
        atom.weight += t;
        return;
      }
    atoms_.push_back({ids_, t});
  }

  const CompactProblem& cp_;
  const std::vector<double>& d_;
  std::vector<double> x0_, W0x0_, x_, W0x_, g_, dv_, W0d_, W0s_, W0v_;
  std::vector<int> ids_;
  std::vector<Atom> atoms_;
};

}  // namespace

MatchingResult solve_fgm(const CompactProblem& cp, const MatcherOptions& options) {
  const int m = cp.m;
  std::vector<double> row_sum(static_cast<std::size_t>(cp.n), 0.0);
  std::vector<double> col_sum(static_cast<std::size_t>(cp.n), 0.0);
  for (int a = 0; a < m; ++a)
    for (int e = cp.adj_begin[a]; e < cp.adj_begin[a + 1]; ++e) {
      row_sum[cp.row[a]] += cp.adj_w[e];
      col_sum[cp.col[cp.adj[e]]] += cp.adj_w[e];
    }
  std::vector<double> d(static_cast<std::size_t>(m));
  for (int a = 0; a < m; ++a) d[a] = row_sum[cp.row[a]] + col_sum[cp.col[a]];

  CompactLap lap(cp);
  // Start as the reference implementation (gmIniUnif(Ct, 'doub')): uniform, doubly stochastic.
  AwayStepAscent ascent(cp, d, uniform_doubly_stochastic(cp));
  AscentOutcome path;
  const int steps = std::max(2, options.fgm_alpha_steps);
  for (int s = 0; s < steps; ++s) {
    const double alpha = double(s) / (steps - 1);
    ascent.run(alpha - 0.5, options.fgm_fw_iterations, options.tolerance, lap, path);
  }
  const std::vector<double>& x = ascent.x();
  // Final discretization of the α = 1 point (a vertex up to Frank-Wolfe's tolerance), then the
  // IPFP polish from the best permutation of the path.
  std::vector<int> ids;
  std::vector<char> mark(static_cast<std::size_t>(m), 0);
  lap.solve(x, ids);
  const double Jd = objective_of(cp, ids, mark);
  if (improves(cp, Jd, ids, path)) {
    path.objective = Jd;
    path.ids = ids;
  }
  std::vector<double> b(static_cast<std::size_t>(m), 0.0);
  for (const int a : path.ids) b[a] = 1.0;
  AscentOutcome polish = ipfp(cp, b, options.max_iterations, options.tolerance, lap);
  if (!improves(cp, polish.objective, polish.ids, path)) {
    polish.ids = path.ids;
    polish.objective = path.objective;
  }
  MatchingResult r;
  r.assignment = to_assignment(cp, polish.ids);
  r.objective = polish.objective;
  r.iterations = path.iterations + polish.iterations;
  r.converged = polish.converged;
  r.solver = "fgm";
  return r;
}

}  // namespace skelsym::detail
