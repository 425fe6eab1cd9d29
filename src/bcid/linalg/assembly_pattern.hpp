// Sparsity pattern of a 3-dof-per-node stiffness matrix and where each element's blocks go.
#pragma once

#include <bcid/core/types.hpp>

#include <vector>

namespace bcid::linalg {

/// The (3#V x 3#V) pattern of node-coupled blocks for a set of 4-node elements, with, for each
/// element, the position in the value array of every 3x3 block, so that assembly is a scatter.
class AssemblyPattern {
public:
    /// Builds the pattern of `tets` (#T x 4) over `num_nodes` nodes.
    AssemblyPattern(const MatX4i& tets, Index num_nodes);

    /// A zero-valued matrix with the full (both triangles) pattern.
    [[nodiscard]] SparseMatrix zero_matrix() const;
    /// Number of stored entries of the pattern.
    [[nodiscard]] Index nonzeros() const { return m_pattern.nonZeros(); }

    /// Offset into valuePtr() of entry (row 3 b_node, column 3 a_node + c) for element t's local
    /// nodes a, b and column component c; rows 3 b_node + 0..2 follow contiguously.
    [[nodiscard]] int offset(Index t, int a, int b, int c) const {
        return m_offsets[static_cast<size_t>(t) * 48 + static_cast<size_t>(a * 12 + b * 3 + c)];
    }

    /// Adds the 12x12 element matrix Ke of element t into `matrix` (which has this pattern).
    void scatter_add(Index t, const Mat12& Ke, SparseMatrix& matrix) const;
    /// The same for the element matrix whose entry (r, c) is entries[r + 12 c][lane] (four
    /// elements' matrices side by side): the same additions in the same order.
    void scatter_add(Index t, const double (*entries)[4], int lane, SparseMatrix& matrix) const;

private:
    SparseMatrix m_pattern;
    std::vector<int> m_offsets;
    // Adds entry(r, c) (r, c < 12) of tet t's matrix into `matrix`.
    template <class Entry>
    void scatter(Index t, const Entry& entry, SparseMatrix& matrix) const;
};

}  // namespace bcid::linalg
