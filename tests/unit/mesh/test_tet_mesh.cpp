#include <bcid/mesh/tet_mesh.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

#include <limits>

#include "support/tiny_meshes.hpp"

namespace bcid::mesh {
namespace {

void expect_error_mentions(const TetMesh& m, const std::string& needle) {
    try {
        check_for_simulation(m, "input.vtu");
        FAIL() << "no error for " << needle;
    } catch (const Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("input.vtu"), std::string::npos) << msg;
        EXPECT_NE(msg.find(needle), std::string::npos) << msg;
    }
}

TEST(TetMesh, SignedVolumeOfUnitTet) {
    const TetMesh m = test::single_tet(2.0);
    EXPECT_NEAR(signed_volume(m.rest_positions, m.tets, 0), 8.0 / 6.0, 1e-14);
}

TEST(TetMesh, ChecksNameTheProblem) {
    EXPECT_NO_THROW(check_for_simulation(test::cube_five_tets(), "cube"));
    expect_error_mentions(TetMesh{}, "empty");
    TetMesh inverted = test::single_tet();
    std::swap(inverted.tets(0, 0), inverted.tets(0, 1));
    expect_error_mentions(inverted, "inverted");
    // Every tet in the other order: a convention, said as such; some of them: counted.
    TetMesh reversed = test::cube_five_tets();
    for (Index t = 0; t < reversed.num_tets(); ++t) std::swap(reversed.tets(t, 1), reversed.tets(t, 2));
    expect_error_mentions(reversed, "all 5 tets are inverted");
    expect_error_mentions(reversed, "swap two nodes of every tet");
    TetMesh some = test::cube_five_tets();
    std::swap(some.tets(3, 1), some.tets(3, 2));
    std::swap(some.tets(4, 1), some.tets(4, 2));
    expect_error_mentions(some, "tet 3 is inverted");
    expect_error_mentions(some, "2 of the 5 tets in all");
    TetMesh flat = test::single_tet();
    flat.rest_positions(3, 2) = 0.0;
    expect_error_mentions(flat, "degenerate");
    TetMesh nan = test::single_tet();
    nan.rest_positions(2, 1) = std::numeric_limits<double>::quiet_NaN();
    expect_error_mentions(nan, "non-finite");
    TetMesh out_of_range = test::single_tet();
    out_of_range.tets(0, 3) = 7;
    expect_error_mentions(out_of_range, "outside");
    TetMesh unused = test::single_tet();
    unused.rest_positions.conservativeResize(5, 3);
    unused.rest_positions.row(4) = Vec3(3, 3, 3);
    expect_error_mentions(unused, "node 4 is not used");
    unused.rest_positions.conservativeResize(7, 3);
    unused.rest_positions.bottomRows(2).setOnes();
    expect_error_mentions(unused, "(3 of the 7 nodes are not)");
}

}  // namespace
}  // namespace bcid::mesh
