// Tests of constraint_regions: the two ends of a beam, kinds splitting a patch, a strip by hand.
#include <bcid/metrics/constraint_regions.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/mesh/extract_boundary.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <utility>

namespace bcid::metrics {
namespace constraint_regions_test {
namespace {

constexpr int kNx = 3, kNy = 3, kNz = 6;  // beam nodes; node (i, j, k) is i + kNx (j + kNy k)

Index node(int i, int j, int k) {
    return i + kNx * (j + kNy * k);
}

// Nodes of the layer k of the beam, ascending.
std::vector<Index> layer(int k) {
    std::vector<Index> out;
    for (int j = 0; j < kNy; ++j)
        for (int i = 0; i < kNx; ++i) out.push_back(node(i, j, k));
    std::sort(out.begin(), out.end());
    return out;
}

struct Beam {
    mesh::TetMesh mesh;
    mesh::BoundarySurface boundary;
};

Beam beam() {
    mesh::TetMesh m = mesh::make_beam({kNx, kNy, kNz}, Vec3(0.01, 0.01, 0.05));
    mesh::BoundarySurface b = mesh::extract_boundary(m.tets, m.num_nodes());
    return {std::move(m), std::move(b)};
}

TEST(ConstraintRegions, TheTwoEndsOfABeam) {
    const Beam b = beam();
    std::vector<Index> nodes = layer(kNz - 1);  // given out of order: the far end first
    const std::vector<Index> near_end = layer(0);
    nodes.insert(nodes.end(), near_end.begin(), near_end.end());
    const std::vector<ConstraintRegion> r =
        constraint_regions(b.boundary.faces, b.mesh.num_nodes(), nodes);
    ASSERT_EQ(r.size(), 2U);
    EXPECT_EQ(r[0].nodes, layer(0));  // ordered by the smallest node
    EXPECT_EQ(r[1].nodes, layer(kNz - 1));
    EXPECT_EQ(r[0].kind, 0);
    // Two adjacent layers make one region, but for the node inside the beam (on no face).
    std::vector<Index> both = layer(0);
    const std::vector<Index> next = layer(1);
    both.insert(both.end(), next.begin(), next.end());
    const std::vector<ConstraintRegion> two =
        constraint_regions(b.boundary.faces, b.mesh.num_nodes(), both);
    ASSERT_EQ(two.size(), 2U);
    EXPECT_EQ(two[0].nodes.size(), 2U * kNx * kNy - 1);
    EXPECT_EQ(two[1].nodes, (std::vector<Index>{node(1, 1, 1)}));
}

TEST(ConstraintRegions, KindsSplitAPatch) {
    const Beam b = beam();
    VecXi kinds = VecXi::Zero(b.mesh.num_nodes());
    std::vector<Index> nodes;
    for (const int k : {0, kNz - 1})
        for (const Index i : layer(k)) {
            nodes.push_back(i);
            kinds[i] = k == 0 ? 1 : 2;  // fixed at the near end, contact at the far one
        }
    std::vector<ConstraintRegion> r =
        constraint_regions(b.boundary.faces, b.mesh.num_nodes(), nodes, kinds);
    ASSERT_EQ(r.size(), 2U);
    EXPECT_EQ(r[0].kind, 1);
    EXPECT_EQ(r[1].kind, 2);
    // The column x = 0 of the near end in contact: it leaves the fixed patch as its own region.
    std::vector<Index> column;
    for (int j = 0; j < kNy; ++j) {
        kinds[node(0, j, 0)] = 2;
        column.push_back(node(0, j, 0));
    }
    r = constraint_regions(b.boundary.faces, b.mesh.num_nodes(), nodes, kinds);
    ASSERT_EQ(r.size(), 3U);
    EXPECT_EQ(r[0].nodes, column);  // node 0 is in it
    EXPECT_EQ(r[0].kind, 2);
    EXPECT_EQ(r[1].kind, 1);
    EXPECT_EQ(r[1].nodes.size(), static_cast<size_t>(kNx * kNy - kNy));
    EXPECT_EQ(r[2].kind, 2);
    // Without kinds the near end is one patch again.
    EXPECT_EQ(constraint_regions(b.boundary.faces, b.mesh.num_nodes(), nodes).size(), 2U);
}

TEST(ConstraintRegions, OverTheTetrahedraAnInteriorNodeJoinsItsSupport) {
    const Beam b = beam();
    // The two first layers, a clamped slab: over the surface the node inside (1, 1, 1) is a
    // region of its own; over the tetrahedra's edges it is held with the rest.
    std::vector<Index> slab = layer(0);
    const std::vector<Index> next = layer(1);
    slab.insert(slab.end(), next.begin(), next.end());
    std::sort(slab.begin(), slab.end());
    ASSERT_EQ(constraint_regions(b.boundary.faces, b.mesh.num_nodes(), slab).size(), 2U);
    const std::vector<ConstraintRegion> one = constraint_regions(b.mesh.tets, b.mesh.num_nodes(), slab);
    ASSERT_EQ(one.size(), 1U);
    EXPECT_EQ(one[0].nodes, slab);
    // The beam's two ends stay two regions (no edge joins them), and kinds still split.
    std::vector<Index> ends = layer(0);
    const std::vector<Index> far_end = layer(kNz - 1);
    ends.insert(ends.end(), far_end.begin(), far_end.end());
    EXPECT_EQ(constraint_regions(b.mesh.tets, b.mesh.num_nodes(), ends).size(), 2U);
    VecXi kinds = VecXi::Zero(b.mesh.num_nodes());
    for (const Index i : layer(0)) kinds[i] = 1;
    for (const Index i : layer(1)) kinds[i] = 2;
    const std::vector<ConstraintRegion> split =
        constraint_regions(b.mesh.tets, b.mesh.num_nodes(), slab, kinds);
    ASSERT_EQ(split.size(), 2U);
    EXPECT_EQ(split[0].nodes, layer(0));
    EXPECT_EQ(split[1].nodes, layer(1));
    EXPECT_EQ(split[1].kind, 2);
    // A tetrahedron naming a node the mesh does not have.
    MatX4i bad = b.mesh.tets;
    bad(3, 2) = static_cast<int>(b.mesh.num_nodes());
    EXPECT_THROW(constraint_regions(bad, b.mesh.num_nodes(), slab), Error);
}

TEST(ConstraintRegions, StripByHand) {
    // Triangles (0 1 2), (1 2 3), ..., (6 7 8): edges join i to i + 1 and i + 2.
    MatX3i faces(7, 3);
    for (int f = 0; f < 7; ++f) faces.row(f) << f, f + 1, f + 2;
    // {0, 2} joined by the edge 0-2, {5} alone (no edge to 2 or 8), {8}, and node 9 on no face.
    const std::vector<ConstraintRegion> r = constraint_regions(faces, 10, {9, 8, 5, 2, 0, 2});
    ASSERT_EQ(r.size(), 4U);
    EXPECT_EQ(r[0].nodes, (std::vector<Index>{0, 2}));  // the repeated node counted once
    EXPECT_EQ(r[1].nodes, (std::vector<Index>{5}));
    EXPECT_EQ(r[2].nodes, (std::vector<Index>{8}));
    EXPECT_EQ(r[3].nodes, (std::vector<Index>{9}));
    // Node 1 joins 0 and 2 with 3; 3 joins 5: one region.
    EXPECT_EQ(constraint_regions(faces, 10, {0, 1, 2, 3, 5}).size(), 1U);
    EXPECT_TRUE(constraint_regions(faces, 10, {}).empty());
}

TEST(ConstraintRegions, BadInput) {
    MatX3i faces(1, 3);
    faces << 0, 1, 2;
    EXPECT_THROW(constraint_regions(faces, 3, {3}), Error);
    EXPECT_THROW(constraint_regions(faces, 3, {0}, VecXi::Zero(2)), Error);
    faces << 0, 1, 5;
    EXPECT_THROW(constraint_regions(faces, 3, {0}), Error);
}

}  // namespace
}  // namespace constraint_regions_test
}  // namespace bcid::metrics
