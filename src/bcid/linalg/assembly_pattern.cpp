// Node-block sparsity pattern built from node adjacency; element blocks located once.
#include <bcid/linalg/assembly_pattern.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>

namespace bcid::linalg {

AssemblyPattern::AssemblyPattern(const MatX4i& tets, Index num_nodes) {
    std::vector<std::vector<int>> neighbours(static_cast<size_t>(num_nodes));
    for (Index t = 0; t < tets.rows(); ++t)
        for (int a = 0; a < 4; ++a)
            for (int b = 0; b < 4; ++b)
                neighbours[static_cast<size_t>(tets(t, a))].push_back(tets(t, b));
    Index nnz = 0;
    for (auto& list : neighbours) {
        std::sort(list.begin(), list.end());
        list.erase(std::unique(list.begin(), list.end()), list.end());
        nnz += 9 * static_cast<Index>(list.size());
    }
    const Index n = 3 * num_nodes;
    m_pattern.resize(n, n);
    m_pattern.resizeNonZeros(nnz);
    int* outer = m_pattern.outerIndexPtr();
    int* inner = m_pattern.innerIndexPtr();
    double* values = m_pattern.valuePtr();
    int pos = 0;
    for (Index node = 0; node < num_nodes; ++node)
        for (int c = 0; c < 3; ++c) {
            outer[3 * node + c] = pos;
            for (const int nb : neighbours[static_cast<size_t>(node)])
                for (int k = 0; k < 3; ++k) {
                    inner[pos] = 3 * nb + k;
                    values[pos] = 0.0;
                    ++pos;
                }
        }
    outer[n] = pos;
    BCID_ASSERT(pos == nnz, "pattern size");

    m_offsets.resize(static_cast<size_t>(tets.rows()) * 48);
    for (Index t = 0; t < tets.rows(); ++t)
        for (int a = 0; a < 4; ++a) {
            const auto& list = neighbours[static_cast<size_t>(tets(t, a))];
            for (int b = 0; b < 4; ++b) {
                const auto it = std::lower_bound(list.begin(), list.end(), tets(t, b));
                const int rank = static_cast<int>(it - list.begin());
                for (int c = 0; c < 3; ++c)
                    m_offsets[static_cast<size_t>(t) * 48 + static_cast<size_t>(a * 12 + b * 3 + c)] =
                        outer[3 * tets(t, a) + c] + 3 * rank;
            }
        }
}

SparseMatrix AssemblyPattern::zero_matrix() const { return m_pattern; }

void AssemblyPattern::scatter_add(Index t, const Mat12& Ke, SparseMatrix& matrix) const {
    double* values = matrix.valuePtr();
    for (int a = 0; a < 4; ++a)
        for (int c = 0; c < 3; ++c) {
            const int col = 3 * a + c;
            for (int b = 0; b < 4; ++b) {
                double* dst = values + offset(t, a, b, c);
                dst[0] += Ke(3 * b, col);
                dst[1] += Ke(3 * b + 1, col);
                dst[2] += Ke(3 * b + 2, col);
            }
        }
}

}  // namespace bcid::linalg
