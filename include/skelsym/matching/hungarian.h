#pragma once
/// \file
/// Linear assignment (Hungarian / Kuhn–Munkres with potentials, O(r²c)), maximizing.
/// Dense, for general use (the graph-matching solvers use an internal sparse LAP over their
/// allowed assignments, checked against this one in the tests).

#include <vector>

#include <Eigen/Core>

namespace skelsym {

/// A maximum-weight assignment of rows to distinct columns.
struct LinearAssignmentResult {
  std::vector<int> assignment;  ///< #rows: row i takes column assignment[i]
  double value = 0.0;           ///< Σ C(i, assignment[i]) over allowed entries
  bool feasible = true;         ///< false when every complete assignment uses a forbidden entry
};

/// \brief max over injective maps rows → columns of Σ C(i, σ(i)).
/// \param C  r by c, r ≤ c; an entry equal to −∞ is forbidden (never chosen when a complete
///           assignment avoiding forbidden entries exists). Ties are broken deterministically.
/// \throw InvalidInput if r > c or an entry is NaN or +∞.
LinearAssignmentResult max_weight_assignment(const Eigen::MatrixXd& C);

}  // namespace skelsym
