// Graph matching solvers: exact = brute force, heuristics close to exact on realistic random
// problems, a known reflection recovered, malformed input rejected, determinism.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "skelsym/core/exceptions.h"
#include "skelsym/matching/graph_matching.h"
#include "skelsym/matching/hungarian.h"

using namespace skelsym;

namespace {

// A problem shaped like SIS §4.1: node i may map to itself (K_p = 0.2, or 1 on the backbone) and
// to a few others; K_e = c_d / N_E between matched kNN edges with the D_d path-length criterion
// (σ_d = 0.2), path lengths taken as planar distances.
struct Structure {
  std::vector<std::pair<double, double>> pts;
  std::vector<std::vector<double>> kp;  // n x n, 0 = forbidden
};

MatchingProblem build_problem(const Structure& s, int k) {
  const int n = static_cast<int>(s.pts.size());
  auto len = [&](int i, int j) {
    return std::hypot(s.pts[i].first - s.pts[j].first, s.pts[i].second - s.pts[j].second);
  };
  std::set<std::pair<int, int>> edges;
  const int kk = std::min(n - 1, k);
  for (int i = 0; i < n; ++i) {
    std::vector<int> others;
    for (int j = 0; j < n; ++j)
      if (j != i) others.push_back(j);
    std::stable_sort(others.begin(), others.end(),
                     [&](int a, int b) { return len(i, a) < len(i, b); });
    for (int t = 0; t < kk; ++t) edges.emplace(std::min(i, others[t]), std::max(i, others[t]));
  }
  const double NE = static_cast<double>(edges.size());
  auto ratio = [](double a, double b) { return a + b > 0.0 ? std::abs(a - b) / (a + b) : 0.0; };
  std::vector<Eigen::Triplet<double>> trip;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (s.kp[i][j] > 0.0)
        trip.emplace_back(MatchingProblem::index(n, i, j), MatchingProblem::index(n, i, j),
                          s.kp[i][j]);
  for (const auto& [i, j] : edges)
    for (int ip = 0; ip < n; ++ip)
      for (int jp = 0; jp < n; ++jp) {
        if (ip == jp || s.kp[i][ip] <= 0.0 || s.kp[j][jp] <= 0.0) continue;
        if (!edges.count({std::min(ip, jp), std::max(ip, jp)})) continue;
        const double D = std::max(ratio(len(i, j), len(ip, jp)), ratio(len(i, jp), len(ip, j)));
        if (D >= 0.4) continue;
        const double ke = std::exp(-2.0 * D * D / 0.04) / NE;
        const int a = MatchingProblem::index(n, i, ip);
        const int b = MatchingProblem::index(n, j, jp);
        trip.emplace_back(a, b, ke / 2);
        trip.emplace_back(b, a, ke / 2);
      }
  MatchingProblem p;
  p.n = n;
  p.W.resize(n * n, n * n);
  p.W.setFromTriplets(trip.begin(), trip.end());
  return p;
}

MatchingProblem random_problem(std::mt19937& rng, int n, int k = 6, int max_others = 3) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Structure s;
  s.kp.assign(n, std::vector<double>(n, 0.0));
  for (int i = 0; i < n; ++i) {
    s.pts.emplace_back(u01(rng), u01(rng));
    s.kp[i][i] = 0.2;
  }
  std::uniform_int_distribution<int> count(1, max_others);
  std::uniform_int_distribution<int> node(0, n - 1);
  for (int i = 0; i < n; ++i) {
    const int c = count(rng);
    for (int t = 0; t < c; ++t) {
      const int j = node(rng);
      if (j == i) continue;
      const double v = 1.0 - u01(rng);  // (0, 1]
      s.kp[i][j] = s.kp[j][i] = v;      // node similarity c(i, i') is symmetric
    }
  }
  return build_problem(s, k);
}

// n = 2·pairs + axis nodes; node 2t and 2t+1 are mirror images, axis nodes (on P) map to
// themselves with K_p = 1. Distractors with K_p = 0.5 between non-partners.
MatchingProblem symmetric_problem(int pairs, int axis, std::vector<int>& reflection,
                                  unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const int n = 2 * pairs + axis;
  Structure s;
  s.kp.assign(n, std::vector<double>(n, 0.0));
  reflection.resize(n);
  for (int t = 0; t < pairs; ++t) {
    const double x = 0.2 + u01(rng), y = 3.0 * u01(rng);
    s.pts.emplace_back(x, y);
    s.pts.emplace_back(-x, y);
    reflection[2 * t] = 2 * t + 1;
    reflection[2 * t + 1] = 2 * t;
  }
  for (int t = 0; t < axis; ++t) {
    s.pts.emplace_back(0.0, 3.0 * u01(rng));
    reflection[2 * pairs + t] = 2 * pairs + t;
  }
  for (int i = 0; i < n; ++i) {
    s.kp[i][i] = i >= 2 * pairs ? 1.0 : 0.2;
    if (i < 2 * pairs) s.kp[i][reflection[i]] = 0.9;
  }
  for (int t = 0; t + 2 < 2 * pairs; t += 2) s.kp[t][t + 3] = s.kp[t + 3][t] = 0.5;
  return build_problem(s, 6);
}

bool allowed(const MatchingProblem& p, int i, int j) {
  const int a = MatchingProblem::index(p.n, i, j);
  return p.W.coeff(a, a) > 0.0;
}

// Exhaustive enumeration of the permutations that use allowed assignments only.
double brute_force(const MatchingProblem& p, bool involutions_only) {
  std::vector<int> perm(p.n, -1);
  std::vector<char> used(p.n, 0);
  double best = -1.0;
  auto rec = [&](auto&& self, int i) -> void {
    if (i == p.n) {
      if (involutions_only)
        for (int r = 0; r < p.n; ++r)
          if (perm[perm[r]] != r) return;
      best = std::max(best, matching_objective(p, perm));
      return;
    }
    for (int j = 0; j < p.n; ++j)
      if (!used[j] && allowed(p, i, j)) {
        used[j] = 1;
        perm[i] = j;
        self(self, i + 1);
        used[j] = 0;
      }
  };
  rec(rec, 0);
  return best;
}

void require_valid(const MatchingProblem& p, const MatchingResult& r) {
  REQUIRE(static_cast<int>(r.assignment.size()) == p.n);
  std::vector<int> sorted = r.assignment;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < p.n; ++i) {
    REQUIRE(sorted[i] == i);
    REQUIRE(allowed(p, i, r.assignment[i]));
  }
  REQUIRE(r.objective == Approx(matching_objective(p, r.assignment)).epsilon(1e-12));
}

}  // namespace

TEST_CASE("exact matcher equals brute force", "[matching]") {
  std::mt19937 rng(20240611);
  for (int n = 3; n <= 10; ++n)
    for (int rep = 0; rep < 12; ++rep) {
      const MatchingProblem p = random_problem(rng, n, rep % 2 ? 3 : 6);
      for (const bool inv : {false, true}) {
        MatcherOptions o;
        o.involutions_only = inv;
        const MatchingResult r = make_matcher(MatcherKind::Exact, o)->solve(p);
        INFO("n " << n << " rep " << rep << " involutions " << inv);
        require_valid(p, r);
        REQUIRE(r.optimal);
        REQUIRE(r.converged);
        REQUIRE(r.objective == Approx(brute_force(p, inv)).epsilon(1e-12));
        if (inv)
          for (int i = 0; i < n; ++i) REQUIRE(r.assignment[r.assignment[i]] == i);
      }
    }
}

TEST_CASE("heuristic matchers come close to exact on realistic problems", "[matching]") {
  std::mt19937 rng(7);
  for (const MatcherKind kind : {MatcherKind::SpectralIpfp, MatcherKind::Fgm}) {
    const auto matcher = make_matcher(kind);
    const auto exact = make_matcher(MatcherKind::Exact);
    int cases = 0, close = 0;
    double sum_ratio = 0.0;
    std::mt19937 local = rng;
    for (int n = 3; n <= 10; ++n)
      for (int rep = 0; rep < 25; ++rep) {
        const MatchingProblem p = random_problem(local, n);
        const MatchingResult e = exact->solve(p);
        const MatchingResult h = matcher->solve(p);
        require_valid(p, h);
        REQUIRE(h.objective <= e.objective * (1 + 1e-12));
        const double ratio = h.objective / e.objective;
        ++cases;
        sum_ratio += ratio;
        if (ratio >= 0.99) ++close;
      }
    INFO(matcher->name() << ": " << close << "/" << cases << " within 1%, mean ratio "
                         << sum_ratio / cases);
    CHECK(close >= 0.95 * cases);
    CHECK(sum_ratio / cases >= 0.99);
  }
}

TEST_CASE("a known reflection is recovered by every solver", "[matching]") {
  for (const auto& [pairs, axis] : {std::pair{2, 1}, std::pair{4, 1}, std::pair{5, 0}}) {
    std::vector<int> reflection;
    const MatchingProblem p = symmetric_problem(pairs, axis, reflection, 3u + pairs);
    // The reflection is the optimum (brute force) ...
    REQUIRE(matching_objective(p, reflection) == Approx(brute_force(p, false)).epsilon(1e-12));
    // ... and each solver returns exactly it.
    for (const MatcherKind kind :
         {MatcherKind::Exact, MatcherKind::SpectralIpfp, MatcherKind::Fgm, MatcherKind::Auto}) {
      const MatchingResult r = make_matcher(kind)->solve(p);
      INFO(r.solver << " pairs " << pairs);
      CHECK(r.assignment == reflection);
    }
  }
  std::vector<int> reflection;  // larger than exact_max_nodes: Auto takes the heuristic
  const MatchingProblem big = symmetric_problem(14, 4, reflection, 11u);
  for (const MatcherKind kind : {MatcherKind::SpectralIpfp, MatcherKind::Fgm, MatcherKind::Auto})
    CHECK(make_matcher(kind)->solve(big).assignment == reflection);
  MatcherOptions inv;
  inv.involutions_only = true;
  const MatchingResult r = make_matcher(MatcherKind::Exact, inv)->solve(big);
  CHECK(r.optimal);
  CHECK(r.assignment == reflection);
}

TEST_CASE("malformed matching problems throw InvalidInput", "[matching]") {
  std::mt19937 rng(1);
  const MatchingProblem good = random_problem(rng, 5);
  for (const MatcherKind kind : {MatcherKind::Exact, MatcherKind::SpectralIpfp, MatcherKind::Fgm}) {
    const auto m = make_matcher(kind);
    MatchingProblem p = good;
    p.n = 4;  // W is 25 x 25
    CHECK_THROWS_AS(m->solve(p), InvalidInput);
    p = good;
    p.n = 0;
    CHECK_THROWS_AS(m->solve(p), InvalidInput);
    p = good;
    p.W.coeffRef(0, 6) += 0.5;  // asymmetric
    CHECK_THROWS_AS(m->solve(p), InvalidInput);
    p = good;
    p.W.coeffRef(0, 6) = -0.1;
    p.W.coeffRef(6, 0) = -0.1;  // symmetric but negative
    CHECK_THROWS_AS(m->solve(p), InvalidInput);
    p = good;
    p.W.coeffRef(6, 6) = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_AS(m->solve(p), InvalidInput);
    p = good;
    for (int j = 0; j < 5; ++j) p.W.coeffRef(j, j) = 0.0;  // node 0 has no allowed assignment
    CHECK_THROWS_AS(m->solve(p), InvalidInput);
    // Rows 0 and 1 may only go to column 0: no permutation exists (Hall's condition fails).
    p.n = 3;
    p.W.resize(9, 9);
    p.W.coeffRef(0, 0) = 1.0;
    p.W.coeffRef(3, 3) = 1.0;
    p.W.coeffRef(8, 8) = 1.0;
    p.W.coeffRef(5, 5) = 1.0;
    CHECK_THROWS_AS(m->solve(p), InvalidInput);
  }
  CHECK_THROWS_AS(matching_objective(good, {0, 1, 2}), InvalidInput);
  CHECK_THROWS_AS(matching_objective(good, {0, 1, 2, 3, 3}), InvalidInput);
  CHECK_THROWS_AS(matcher_kind_from_string("simulated-annealing"), InvalidInput);
  CHECK(matcher_kind_from_string("IPFP") == MatcherKind::SpectralIpfp);
  CHECK(matcher_kind_from_string("fgm") == MatcherKind::Fgm);
  CHECK(matcher_kind_from_string("exact") == MatcherKind::Exact);
  CHECK(matcher_kind_from_string("auto") == MatcherKind::Auto);
}

TEST_CASE("matchers are deterministic", "[matching]") {
  std::mt19937 rng(99);
  for (int rep = 0; rep < 5; ++rep) {
    const MatchingProblem p = random_problem(rng, 14 + rep * 4);
    for (const MatcherKind kind :
         {MatcherKind::Exact, MatcherKind::SpectralIpfp, MatcherKind::Fgm, MatcherKind::Auto}) {
      const MatchingResult a = make_matcher(kind)->solve(p);
      const MatchingResult b = make_matcher(kind)->solve(p);
      CHECK(a.assignment == b.assignment);
      CHECK(a.objective == b.objective);
      CHECK(a.iterations == b.iterations);
    }
  }
}

TEST_CASE("exact search reports an exhausted budget instead of failing", "[matching]") {
  std::mt19937 rng(5);
  const MatchingProblem p = random_problem(rng, 10, 6, 4);
  MatcherOptions o;
  o.exact_max_search_nodes = 3;
  const MatchingResult r = make_matcher(MatcherKind::Exact, o)->solve(p);
  CHECK_FALSE(r.converged);
  CHECK_FALSE(r.optimal);
  require_valid(p, r);
  const MatchingResult full = make_matcher(MatcherKind::Exact)->solve(p);
  CHECK(full.optimal);
  CHECK(r.objective <= full.objective * (1 + 1e-12));
}

TEST_CASE("Auto uses exact search up to exact_max_nodes", "[matching]") {
  std::mt19937 rng(3);
  const auto m = make_matcher(MatcherKind::Auto);
  CHECK(m->solve(random_problem(rng, 12)).solver == "exact");
  CHECK(m->solve(random_problem(rng, 13)).solver == "fgm");
}

TEST_CASE("without edge terms every solver finds the optimal linear assignment", "[matching]") {
  // W diagonal only: J is linear and the optimum is a LAP over the allowed assignments, which
  // the dense Hungarian (max_weight_assignment) solves independently of the solvers' sparse one.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (const int n : {3, 7, 12, 20, 31}) {
    for (int rep = 0; rep < 10; ++rep) {
      Eigen::MatrixXd C = Eigen::MatrixXd::Constant(n, n, -std::numeric_limits<double>::infinity());
      std::vector<Eigen::Triplet<double>> t;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
          if (i == j || u01(rng) < 4.0 / n) {
            C(i, j) = 1.0 - u01(rng);  // (0, 1]
            t.emplace_back(MatchingProblem::index(n, i, j), MatchingProblem::index(n, i, j), C(i, j));
          }
      MatchingProblem p;
      p.n = n;
      p.W.resize(n * n, n * n);
      p.W.setFromTriplets(t.begin(), t.end());
      const double best = max_weight_assignment(C).value;
      for (const MatcherKind kind : {MatcherKind::Fgm, MatcherKind::SpectralIpfp}) {
        const MatchingResult r = make_matcher(kind)->solve(p);
        require_valid(p, r);
        CHECK(r.objective == Approx(best).epsilon(1e-12));
      }
    }
  }
}

TEST_CASE("max_weight_assignment equals brute force", "[matching]") {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 2.0);
  for (int rep = 0; rep < 60; ++rep) {
    const int r = 1 + rep % 5;
    const int c = r + (rep / 5) % 3;
    Eigen::MatrixXd C(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j)
        C(i, j) = u(rng) < -0.4 ? -std::numeric_limits<double>::infinity() : u(rng);
    // Brute force over injective maps.
    std::vector<int> cols(c);
    std::iota(cols.begin(), cols.end(), 0);
    double best = -std::numeric_limits<double>::infinity();
    do {
      double v = 0.0;
      for (int i = 0; i < r; ++i) v += C(i, cols[i]);
      best = std::max(best, v);
    } while (std::next_permutation(cols.begin(), cols.end()));
    const LinearAssignmentResult res = max_weight_assignment(C);
    INFO("rep " << rep);
    REQUIRE(res.feasible == std::isfinite(best));
    if (res.feasible) REQUIRE(res.value == Approx(best).epsilon(1e-12).margin(1e-12));
    std::set<int> distinct(res.assignment.begin(), res.assignment.end());
    REQUIRE(static_cast<int>(distinct.size()) == r);
  }
  CHECK_THROWS_AS(max_weight_assignment(Eigen::MatrixXd::Zero(3, 2)), InvalidInput);
  Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(2, 2);
  bad(1, 1) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(max_weight_assignment(bad), InvalidInput);
}

// Measurement behind docs/matching.md (hidden: run with "[.matching-bench]").
TEST_CASE("matching benchmark", "[.matching-bench]") {
  using clk = std::chrono::steady_clock;
  std::printf("accuracy, n = 3..10, 25 problems per n (k = 6):\n");
  {
    std::mt19937 rng(7);
    for (const MatcherKind kind : {MatcherKind::SpectralIpfp, MatcherKind::Fgm}) {
      std::mt19937 local = rng;
      int cases = 0, close = 0, exact_hits = 0;
      double sum = 0.0, worst = 1.0;
      for (int n = 3; n <= 10; ++n)
        for (int rep = 0; rep < 25; ++rep) {
          const MatchingProblem p = random_problem(local, n);
          const double e = make_matcher(MatcherKind::Exact)->solve(p).objective;
          const double h = make_matcher(kind)->solve(p).objective;
          ++cases;
          sum += h / e;
          worst = std::min(worst, h / e);
          close += h / e >= 0.99;
          exact_hits += h >= e * (1 - 1e-12);
        }
      std::printf("  %-14s within 1%%: %d/%d, optimal: %d/%d, mean %.5f, worst %.4f\n",
                  make_matcher(kind)->name().c_str(), close, cases, exact_hits, cases, sum / cases,
                  worst);
    }
  }
  std::printf("timing (mean per solve, 200 problems, k = 6, up to 3 others per node):\n");
  for (const int n : {5, 8, 12, 18, 32}) {
    std::mt19937 rng(1000 + n);
    std::vector<MatchingProblem> ps;
    for (int t = 0; t < 200; ++t) ps.push_back(random_problem(rng, n));
    std::vector<double> exact_obj;
    MatcherOptions inv;
    inv.involutions_only = true;
    struct Entry { const char* label; MatcherKind kind; MatcherOptions opt; };
    const std::vector<Entry> entries = {{"exact", MatcherKind::Exact, {}},
                                        {"exact-inv", MatcherKind::Exact, inv},
                                        {"spectral-ipfp", MatcherKind::SpectralIpfp, {}},
                                        {"fgm", MatcherKind::Fgm, {}}};
    for (const auto& en : entries) {
      const auto m = make_matcher(en.kind, en.opt);
      double total = 0.0, sum_ratio = 0.0, worst = 1.0;
      int optimal = 0, not_done = 0;
      long long nodes = 0;
      for (std::size_t t = 0; t < ps.size(); ++t) {
        const auto t0 = clk::now();
        const MatchingResult r = m->solve(ps[t]);
        total += std::chrono::duration<double>(clk::now() - t0).count();
        if (en.kind == MatcherKind::Exact && !en.opt.involutions_only) {
          exact_obj.push_back(r.objective);
          optimal += r.optimal;
          not_done += !r.converged;
          nodes += r.search_nodes;
        } else if (en.kind == MatcherKind::Exact) {
          not_done += !r.converged;
          nodes += r.search_nodes;
        } else {
          const double ratio = r.objective / exact_obj[t];
          sum_ratio += ratio;
          worst = std::min(worst, ratio);
        }
      }
      std::printf("  n=%2d %-14s %9.1f us", n, en.label, 1e6 * total / ps.size());
      if (en.kind == MatcherKind::Exact)
        std::printf("  nodes/solve %lld, budget hit %d\n", nodes / (long long)ps.size(), not_done);
      else
        std::printf("  ratio to exact: mean %.5f worst %.4f\n", sum_ratio / ps.size(), worst);
    }
  }
}
