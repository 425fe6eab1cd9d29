// Eigen type aliases and index type used across bcid (SI units everywhere inside the library).
#pragma once

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include <cstdint>

namespace bcid {

/// Index type for nodes, elements, rows.
using Index = std::int64_t;

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Vec9 = Eigen::Matrix<double, 9, 1>;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat9 = Eigen::Matrix<double, 9, 9>;
using Mat12 = Eigen::Matrix<double, 12, 12>;
using Mat9x12 = Eigen::Matrix<double, 9, 12>;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;

/// Row-major (#V x 3) positions, so that a node's coordinates are contiguous.
using MatX3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// Row-major (#T x 4) tetrahedron node indices.
using MatX4i = Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor>;
/// Row-major (#F x 3) triangle node indices.
using MatX3i = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
using VecXi = Eigen::VectorXi;

/// Column-major sparse matrix with int storage indices (what CHOLMOD and Eigen solvers expect).
using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
/// Row-major sparse matrix, used for constraint Jacobians (one row per constraint).
using SparseRowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;
using Triplet = Eigen::Triplet<double, int>;

/// Flattened view of a row-major (#V x 3) matrix as a 3#V vector (x0 y0 z0 x1 ...).
inline Eigen::Map<VecX> flat(MatX3& m) { return {m.data(), m.size()}; }
/// Const flattened view of a row-major (#V x 3) matrix as a 3#V vector.
inline Eigen::Map<const VecX> flat(const MatX3& m) { return {m.data(), m.size()}; }
/// Row-major (#V x 3) view of a 3#V vector.
inline Eigen::Map<MatX3> as_rows(VecX& v) { return {v.data(), v.size() / 3, 3}; }
/// Const row-major (#V x 3) view of a 3#V vector.
inline Eigen::Map<const MatX3> as_rows(const VecX& v) { return {v.data(), v.size() / 3, 3}; }

/// Sum of the rows of a (#V x 3) matrix, taken in row order: the same double wherever the result
/// lies in memory (Eigen's colwise().sum() into a Vec3 mixes packet and scalar reductions by the
/// destination's alignment, so a total of forces moved in its last bits with a struct's layout).
inline Vec3 sum_of_rows(const MatX3& m) {
    Vec3 total = Vec3::Zero();
    for (Index i = 0; i < m.rows(); ++i)
        for (int a = 0; a < 3; ++a) total[a] += m(i, a);
    return total;
}

/// Length of the diagonal of the axis-aligned box around the points (0 for none): a body's size.
inline double bounding_box_diagonal(const MatX3& points) {
    if (points.rows() == 0) return 0.0;
    return (points.colwise().maxCoeff() - points.colwise().minCoeff()).norm();
}

}  // namespace bcid
