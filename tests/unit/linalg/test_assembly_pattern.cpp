#include <bcid/linalg/assembly_pattern.hpp>

#include <gtest/gtest.h>

#include "support/tiny_meshes.hpp"

namespace bcid::linalg {
namespace {

TEST(AssemblyPattern, ScatterMatchesDenseAssembly) {
    const mesh::TetMesh m = test::cube_five_tets();
    const AssemblyPattern pattern(m.tets, m.num_nodes());
    SparseMatrix K = pattern.zero_matrix();
    MatX dense = MatX::Zero(24, 24);
    std::mt19937 rng{0};
    std::uniform_real_distribution<double> u(-1, 1);
    for (Index t = 0; t < m.num_tets(); ++t) {
        Mat12 Ke;
        for (int i = 0; i < 144; ++i) Ke.data()[i] = u(rng);
        pattern.scatter_add(t, Ke, K);
        for (int a = 0; a < 4; ++a)
            for (int b = 0; b < 4; ++b)
                dense.block<3, 3>(3 * m.tets(t, a), 3 * m.tets(t, b)) += Ke.block<3, 3>(3 * a, 3 * b);
    }
    EXPECT_LT((MatX(K) - dense).cwiseAbs().maxCoeff(), 1e-14);
}

}  // namespace
}  // namespace bcid::linalg
