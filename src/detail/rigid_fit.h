#pragma once
// The rotation that takes one point set onto another best in the least-squares sense
// (Kabsch), shared by the extrinsic straightening and the chain ends' refinement. Private.

#include <cstddef>
#include <vector>

#include <Eigen/SVD>

#include "skelsym/core/types.h"

namespace skelsym::detail {

/// The rotation (det = +1) R minimizing Σ ‖R (P_k − p̄) − (Q_k − q̄)‖², with the means p̄, q̄
/// of P and Q returned in `p_mean`, `q_mean`. P and Q have the same, non-zero size.
inline Eigen::Matrix3d best_rotation(const std::vector<Vec3>& P, const std::vector<Vec3>& Q,
                                     Vec3& p_mean, Vec3& q_mean) {
  p_mean.setZero();
  q_mean.setZero();
  for (std::size_t k = 0; k < P.size(); ++k) p_mean += P[k], q_mean += Q[k];
  p_mean /= static_cast<double>(P.size());
  q_mean /= static_cast<double>(Q.size());
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < P.size(); ++k) H += (P[k] - p_mean) * (Q[k] - q_mean).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixV() * D * svd.matrixU().transpose();
}

}  // namespace skelsym::detail
