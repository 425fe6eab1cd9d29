// Tests of coincident-vertex merging: tolerance, exact mode, order and renumbering.
#include <bcid/mesh/merge_vertices.hpp>

#include <gtest/gtest.h>

#include <limits>

#include <cmath>
#include <random>

namespace bcid::mesh {
namespace {

constexpr double kTolerance = 1e-9;  // m

TEST(MergeVertices, MergesWithinTheToleranceAcrossCellBoundaries) {
    // Copies closer than the tolerance, on both sides of grid cell boundaries, at random.
    std::mt19937 rng{0};
    std::uniform_real_distribution<double> uniform(-0.05, 0.05);
    std::uniform_real_distribution<double> offset(-0.5 * kTolerance / std::sqrt(3.0),
                                                  0.5 * kTolerance / std::sqrt(3.0));
    constexpr Index kDistinct = 200;
    MatX3 positions(3 * kDistinct, 3);
    for (Index i = 0; i < kDistinct; ++i) {
        positions.row(i) << uniform(rng), uniform(rng), uniform(rng);
        for (Index c = 1; c < 3; ++c)
            positions.row(c * kDistinct + i) =
                positions.row(i) + Eigen::RowVector3d(offset(rng), offset(rng), offset(rng));
    }
    const std::vector<int> representative = coincident_representatives(positions, kTolerance);
    for (Index i = 0; i < 3 * kDistinct; ++i)
        EXPECT_EQ(representative[static_cast<size_t>(i)], i % kDistinct) << "vertex " << i;
}

TEST(MergeVertices, KeepsVerticesFartherThanTheToleranceAndExactModeIsExact) {
    MatX3 positions(4, 3);
    positions << 0, 0, 0, 2e-9, 0, 0, 0, 0, 0, 1e-16, 0, 0;
    EXPECT_EQ(coincident_representatives(positions, kTolerance), (std::vector<int>{0, 1, 0, 0}));
    EXPECT_EQ(coincident_representatives(positions, 0.0), (std::vector<int>{0, 1, 0, 3}));
    EXPECT_TRUE(coincident_representatives(MatX3(0, 3), kTolerance).empty());
}

TEST(MergeVertices, RenumbersFacesAndKeepsUnusedRepresentativesInOrder) {
    // Two triangles sharing an edge, written as a soup, and an unused vertex in between.
    SurfaceMesh soup;
    soup.positions.resize(7, 3);
    soup.positions << 0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 5, 5, 1, 0, 0, 1, 1, 0, 0, 1, 0;
    soup.faces.resize(2, 3);
    soup.faces << 0, 1, 2, 4, 5, 6;
    const SurfaceMesh merged = merge_coincident_vertices(soup, 0.0);
    ASSERT_EQ(merged.num_vertices(), 5);
    EXPECT_EQ(merged.positions.topRows(4), soup.positions.topRows(4));
    EXPECT_EQ(merged.positions.row(4), soup.positions.row(5));
    EXPECT_EQ(merged.faces.row(0), Eigen::RowVector3i(0, 1, 2));
    EXPECT_EQ(merged.faces.row(1), Eigen::RowVector3i(1, 4, 2));
}

// Coordinates far beyond the grid's integer range (and NaN, which matches nothing) used to
// overflow the cell index.
TEST(MergeVertices, HugeAndNonFiniteCoordinatesKeepTheirOwnCells) {
    MatX3 positions(5, 3);
    positions << 0, 0, 0, 1e300, 0, 0, 1e300, 0, 0, std::numeric_limits<double>::quiet_NaN(), 0, 0,
        -1e300, 1e300, 0;
    const std::vector<int> representative = coincident_representatives(positions, 1e-3);
    EXPECT_EQ(representative, (std::vector<int>{0, 1, 1, 3, 4}));
    const std::vector<int> exact = coincident_representatives(positions, 0.0);
    EXPECT_EQ(exact, (std::vector<int>{0, 1, 1, 3, 4}));
}

}  // namespace
}  // namespace bcid::mesh
