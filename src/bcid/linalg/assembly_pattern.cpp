// Node-block sparsity pattern built from node adjacency; element blocks located once.
#include <bcid/linalg/assembly_pattern.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>

namespace bcid::linalg {

AssemblyPattern::AssemblyPattern(const MatX4i& tets, Index num_nodes) {
    // Each node's neighbours (itself included), sorted and unique, in one flat array: every tet
    // lists its four nodes under each of its four nodes (counted, then filled), each node's
    // list is then sorted and its repeats dropped in place.
    std::vector<Index> start(static_cast<size_t>(num_nodes) + 1, 0);
    for (Index t = 0; t < tets.rows(); ++t)
        for (int a = 0; a < 4; ++a) start[static_cast<size_t>(tets(t, a)) + 1] += 4;
    for (size_t v = 0; v < static_cast<size_t>(num_nodes); ++v) start[v + 1] += start[v];
    std::vector<int> listed(static_cast<size_t>(start.back()));
    {
        std::vector<Index> fill(start.begin(), start.end() - 1);
        for (Index t = 0; t < tets.rows(); ++t)
            for (int a = 0; a < 4; ++a) {
                Index& at = fill[static_cast<size_t>(tets(t, a))];
                for (int b = 0; b < 4; ++b) listed[static_cast<size_t>(at++)] = tets(t, b);
            }
    }
    std::vector<Index> first(static_cast<size_t>(num_nodes) + 1, 0);  // the unique lists' bounds
    Index nnz = 0;
    for (size_t v = 0; v < static_cast<size_t>(num_nodes); ++v) {
        const auto begin = listed.begin() + start[v], end = listed.begin() + start[v + 1];
        std::sort(begin, end);
        const auto last = std::unique(begin, end);
        first[v + 1] = first[v] + (last - begin);
        if (first[v] != start[v]) std::copy(begin, last, listed.begin() + first[v]);  // compacted: first[v] < start[v]
        nnz += 9 * static_cast<Index>(last - begin);
    }
    const auto list_of = [&](Index v) {
        return std::pair{listed.begin() + first[static_cast<size_t>(v)], listed.begin() + first[static_cast<size_t>(v) + 1]};
    };
    const Index n = 3 * num_nodes;
    m_pattern.resize(n, n);
    m_pattern.resizeNonZeros(nnz);
    int* outer = m_pattern.outerIndexPtr();
    int* inner = m_pattern.innerIndexPtr();
    double* values = m_pattern.valuePtr();
    int pos = 0;
    for (Index node = 0; node < num_nodes; ++node) {
        const auto [begin, end] = list_of(node);
        for (int c = 0; c < 3; ++c) {
            outer[3 * node + c] = pos;
            for (auto nb = begin; nb != end; ++nb)
                for (int k = 0; k < 3; ++k) {
                    inner[pos] = 3 * *nb + k;
                    values[pos] = 0.0;
                    ++pos;
                }
        }
    }
    outer[n] = pos;
    BCID_ASSERT(pos == nnz, "pattern size");

    m_offsets.resize(static_cast<size_t>(tets.rows()) * 48);
    for (Index t = 0; t < tets.rows(); ++t)
        for (int a = 0; a < 4; ++a) {
            const auto [begin, end] = list_of(tets(t, a));
            for (int b = 0; b < 4; ++b) {
                const auto it = std::lower_bound(begin, end, tets(t, b));
                const int rank = static_cast<int>(it - begin);
                for (int c = 0; c < 3; ++c)
                    m_offsets[static_cast<size_t>(t) * 48 + static_cast<size_t>(a * 12 + b * 3 + c)] =
                        outer[3 * tets(t, a) + c] + 3 * rank;
            }
        }
}

SparseMatrix AssemblyPattern::zero_matrix() const { return m_pattern; }

template <class Entry>
void AssemblyPattern::scatter(Index t, const Entry& entry, SparseMatrix& matrix) const {
    double* values = matrix.valuePtr();
    for (int a = 0; a < 4; ++a)
        for (int c = 0; c < 3; ++c) {
            const int col = 3 * a + c;
            for (int b = 0; b < 4; ++b) {
                double* dst = values + offset(t, a, b, c);
                dst[0] += entry(3 * b, col);
                dst[1] += entry(3 * b + 1, col);
                dst[2] += entry(3 * b + 2, col);
            }
        }
}

void AssemblyPattern::scatter_add(Index t, const Mat12& Ke, SparseMatrix& matrix) const {
    scatter(t, [&](int r, int c) { return Ke(r, c); }, matrix);
}

void AssemblyPattern::scatter_add(Index t, const double (*entries)[4], int lane, SparseMatrix& matrix) const {
    scatter(t, [&](int r, int c) { return entries[r + 12 * c][lane]; }, matrix);
}

}  // namespace bcid::linalg
