#include "skelsym/matching/hungarian.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "detail/lap_core.h"
#include "skelsym/core/exceptions.h"

namespace skelsym {
namespace detail {

void lap_min(int r, int c, const double* cost, int* out, LapWorkspace& ws) {
  // Potentials u (rows), v (columns); p[j] = row matched to column j (1-based, 0 = none).
  // Strict '<' in the column scan breaks ties by the lowest column index.
  const double inf = std::numeric_limits<double>::infinity();
  ws.u.assign(static_cast<std::size_t>(r) + 1, 0.0);
  ws.v.assign(static_cast<std::size_t>(c) + 1, 0.0);
  ws.p.assign(static_cast<std::size_t>(c) + 1, 0);
  ws.way.assign(static_cast<std::size_t>(c) + 1, 0);
  for (int i = 1; i <= r; ++i) {
    ws.p[0] = i;
    int j0 = 0;
    ws.minv.assign(static_cast<std::size_t>(c) + 1, inf);
    ws.used.assign(static_cast<std::size_t>(c) + 1, 0);
    do {
      ws.used[j0] = 1;
      const int i0 = ws.p[j0];
      double delta = inf;
      int j1 = 0;
      const double* row = cost + static_cast<std::ptrdiff_t>(i0 - 1) * c;
      for (int j = 1; j <= c; ++j) {
        if (ws.used[j]) continue;
        const double cur = row[j - 1] - ws.u[i0] - ws.v[j];
        if (cur < ws.minv[j]) {
          ws.minv[j] = cur;
          ws.way[j] = j0;
        }
        if (ws.minv[j] < delta) {
          delta = ws.minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= c; ++j) {
        if (ws.used[j]) {
          ws.u[ws.p[j]] += delta;
          ws.v[j] -= delta;
        } else {
          ws.minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (ws.p[j0] != 0);
    do {
      const int j1 = ws.way[j0];
      ws.p[j0] = ws.p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  for (int j = 1; j <= c; ++j)
    if (ws.p[j] != 0) out[ws.p[j] - 1] = j - 1;
}

}  // namespace detail

LinearAssignmentResult max_weight_assignment(const Eigen::MatrixXd& C) {
  const int r = static_cast<int>(C.rows());
  const int c = static_cast<int>(C.cols());
  if (r > c)
    throw InvalidInput("max_weight_assignment: " + std::to_string(r) + " rows but only " +
                       std::to_string(c) + " columns (need rows <= columns; transpose C)");
  LinearAssignmentResult result;
  if (r == 0) return result;
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) {
      const double x = C(i, j);
      if (std::isnan(x) || x == std::numeric_limits<double>::infinity())
        throw InvalidInput("max_weight_assignment: entry (" + std::to_string(i) + ", " +
                           std::to_string(j) + ") is NaN or +inf");
      if (x == -std::numeric_limits<double>::infinity()) continue;
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  if (!(lo <= hi)) lo = hi = 0.0;  // everything forbidden
  // A forbidden entry costs more than any r allowed entries can gain back, so it is used only
  // when no complete assignment avoids it.
  const double penalty = (hi - lo) * (r + 1) + 1.0;
  std::vector<double> cost(static_cast<std::size_t>(r) * c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) {
      const double x = C(i, j);
      cost[static_cast<std::size_t>(i) * c + j] =
          (x == -std::numeric_limits<double>::infinity()) ? (hi - lo) + penalty : hi - x;
    }
  result.assignment.assign(static_cast<std::size_t>(r), -1);
  detail::LapWorkspace ws;
  detail::lap_min(r, c, cost.data(), result.assignment.data(), ws);
  for (int i = 0; i < r; ++i) {
    const double x = C(i, result.assignment[i]);
    if (x == -std::numeric_limits<double>::infinity())
      result.feasible = false;
    else
      result.value += x;
  }
  return result;
}

}  // namespace skelsym
