// Blocked multi-right-hand-side construction of the Delassus operator.
#include <bcid/constraints/delassus.hpp>

#include <bcid/core/error.hpp>
#include <bcid/linalg/inverse_block.hpp>

#include <Eigen/QR>

#include <algorithm>
#include <map>
#include <vector>

namespace bcid::constraints {

MatX delassus_operator(const linalg::SparseSolver& solver, const SparseRowMatrix& jacobian,
                       Index block_size) {
    const Index m = jacobian.rows();
    const Index n = jacobian.cols();
    MatX W(m, m);
    const SparseMatrix Jt = jacobian.transpose();  // (n x m), column-major: columns are rows of J
    for (Index start = 0; start < m; start += block_size) {
        const Index width = std::min(block_size, m - start);
        const MatX rhs = MatX(Jt.middleCols(start, width));
        const MatX X = solver.solve(rhs);  // K^-1 J^T for this block (n x width)
        W.middleCols(start, width) = jacobian * X;
    }
    (void)n;
    return 0.5 * (W + W.transpose());
}

bool rows_act_on_single_nodes(const SparseRowMatrix& jacobian) {
    for (int r = 0; r < jacobian.outerSize(); ++r) {
        Index node = -1;
        for (SparseRowMatrix::InnerIterator it(jacobian, r); it; ++it) {
            if (node >= 0 && it.col() / 3 != node) return false;
            node = it.col() / 3;
        }
    }
    return true;
}

MatX delassus_operator_node_rows(const SparseMatrix& K, const SparseRowMatrix& J) {
    if (!rows_act_on_single_nodes(J)) fail("delassus_operator_node_rows: a row acts on several nodes");
    const Index m = J.rows();
    // Rows per node, as (row, 3-vector).
    std::map<Index, std::vector<std::pair<Index, Vec3>>> by_node;
    for (int r = 0; r < J.outerSize(); ++r) {
        Vec3 v = Vec3::Zero();
        Index node = -1;
        for (SparseRowMatrix::InnerIterator it(J, r); it; ++it) {
            node = it.col() / 3;
            v[it.col() % 3] = it.value();
        }
        if (node >= 0) by_node[node].emplace_back(r, v);
    }
    // Per node: an orthonormal frame Q whose first `rank` axes span its rows; the row in that
    // frame is c = Q^T v, with zeros beyond rank.
    std::vector<Triplet> t;
    std::vector<Index> dofs;
    std::vector<Index> row_node_offset(static_cast<size_t>(m), -1);  // first S slot of the row's node
    std::vector<Eigen::Matrix<double, 3, 1>> row_coeffs(static_cast<size_t>(m), Vec3::Zero());
    std::vector<int> rank_of(static_cast<size_t>(m), 0);
    std::vector<char> rotated(static_cast<size_t>(K.rows() / 3), 0);
    for (const auto& [node, rows] : by_node) {
        Eigen::Matrix<double, 3, Eigen::Dynamic> R(3, static_cast<Index>(rows.size()));
        for (size_t k = 0; k < rows.size(); ++k) R.col(static_cast<Index>(k)) = rows[k].second;
        const Eigen::ColPivHouseholderQR<Eigen::Matrix<double, 3, Eigen::Dynamic>> qr(R);
        const int rank = static_cast<int>(qr.rank());
        const Mat3 Q = qr.householderQ() * Mat3::Identity();
        rotated[static_cast<size_t>(node)] = 1;
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) t.emplace_back(static_cast<int>(3 * node + a), static_cast<int>(3 * node + b), Q(a, b));
        const Index first = static_cast<Index>(dofs.size());
        for (int a = 0; a < rank; ++a) dofs.push_back(3 * node + a);
        for (const auto& [r, v] : rows) {
            row_node_offset[static_cast<size_t>(r)] = first;
            row_coeffs[static_cast<size_t>(r)] = Q.transpose() * v;
            rank_of[static_cast<size_t>(r)] = rank;
        }
    }
    for (Index node = 0; node < K.rows() / 3; ++node)
        if (!rotated[static_cast<size_t>(node)])
            for (int a = 0; a < 3; ++a) t.emplace_back(static_cast<int>(3 * node + a), static_cast<int>(3 * node + a), 1.0);
    SparseMatrix T(K.rows(), K.cols());
    T.setFromTriplets(t.begin(), t.end());
    SparseMatrix Kr = SparseMatrix(T.transpose()) * K * T;
    Kr.makeCompressed();
    const MatX Ws = linalg::inverse_block(Kr, dofs);
    MatX W = MatX::Zero(m, m);
    for (Index i = 0; i < m; ++i) {
        const Index oi = row_node_offset[static_cast<size_t>(i)];
        if (oi < 0) continue;
        for (Index j = 0; j < m; ++j) {
            const Index oj = row_node_offset[static_cast<size_t>(j)];
            if (oj < 0) continue;
            double w = 0.0;
            for (int a = 0; a < rank_of[static_cast<size_t>(i)]; ++a)
                for (int b = 0; b < rank_of[static_cast<size_t>(j)]; ++b)
                    w += row_coeffs[static_cast<size_t>(i)][a] * Ws(oi + a, oj + b) * row_coeffs[static_cast<size_t>(j)][b];
            W(i, j) = w;
        }
    }
    return 0.5 * (W + W.transpose());
}

VecX corrective_motion(const linalg::SparseSolver& solver, const SparseRowMatrix& jacobian,
                       const VecX& lambda) {
    return solver.solve(VecX(jacobian.transpose() * lambda));
}

}  // namespace bcid::constraints
