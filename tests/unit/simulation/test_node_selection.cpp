#include <bcid/simulation/node_selection.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/beam_mesh.hpp>

#include <gtest/gtest.h>

namespace bcid::simulation {
namespace {

TEST(NodeSelection, BoxHalfSpaceAndIds) {
    const mesh::TetMesh m = mesh::make_beam({3, 3, 4}, Vec3(1, 1, 3));
    const auto box = select_nodes(BoxSelector{Vec3(-1, -1, 0), Vec3(2, 2, 0)}, m.rest_positions, 1e-9);
    EXPECT_EQ(box.size(), 9u);
    const auto half = select_nodes(HalfSpaceSelector{Vec3(0, 0, 3), Vec3(0, 0, -1)}, m.rest_positions, 1e-9);
    EXPECT_EQ(half.size(), 9u);  // nodes with z >= 3
    for (const Index i : half) EXPECT_NEAR(m.rest_positions(i, 2), 3.0, 1e-12);
    const auto ids = select_nodes(NodeIdSelector{{5, 2, 5}}, m.rest_positions, 0.0);
    EXPECT_EQ(ids, (std::vector<Index>{2, 5}));
    EXPECT_THROW(select_nodes(NodeIdSelector{{36}}, m.rest_positions, 0.0), Error);
    EXPECT_THROW(select_nodes(HalfSpaceSelector{Vec3::Zero(), Vec3::Zero()}, m.rest_positions, 0.0), Error);
}

}  // namespace
}  // namespace bcid::simulation
