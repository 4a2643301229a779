#pragma once
// ΔΔ for the deformation's normal matrix, without Eigen's sparse product's transposed copies.
// Private.

#include <Eigen/SparseCore>

namespace skelsym::detail {

/// D·D of a symmetric, compressed D with sorted columns. Column j accumulates D_ik·D_kj over
/// the entries k of column j in ascending order, as Eigen's sparse product does, so that the
/// values are the same bits (entries that cancel to zero are kept, as there); it only skips
/// that product's two transposed copies (camel: 4 ms instead of 20).
Eigen::SparseMatrix<double> symmetric_square(const Eigen::SparseMatrix<double>& D);

}  // namespace skelsym::detail
