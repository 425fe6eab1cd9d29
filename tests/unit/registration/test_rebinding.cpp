// Re-binding control: the state history's cycle test and its count of wandering nodes.
#include <bcid/registration/rebinding.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace bcid::registration {
namespace {

// Node 0 alternates with period 2, node 1 with period 3, node 2 stays; node 3 moves on
// (period none): at step k its x is k mm.
MatX3 state(int k, bool fourth_moves) {
    MatX3 x = MatX3::Zero(4, 3);
    x(0, 0) = (k % 2) * 1e-3;
    x(1, 1) = (k % 3) * 1e-3;
    x(3, 2) = fourth_moves ? k * 1e-3 : 0.0;
    return x;
}

TEST(StateHistory, CountsTheNodesWithoutAPeriodOfTheirOwn) {
    StateHistory h;
    StateHistory::Visit v = h.add(state(0, true));
    EXPECT_FALSE(v.step.has_value());
    EXPECT_EQ(v.wandering, 4);
    for (int k = 1; k < 8; ++k) v = h.add(state(k, true));
    // Nodes 0 and 1 come back with their own periods (2 and 3) and node 2 never moved: only
    // node 3 wanders, and the state as a whole does not cycle.
    EXPECT_EQ(v.wandering, 1);
    EXPECT_FALSE(v.cycles);
    EXPECT_DOUBLE_EQ(*v.step, 1e-3);
}

TEST(StateHistory, ACommonPeriodIsACycleAndLeavesNoWanderingNode) {
    StateHistory h;
    StateHistory::Visit v;
    // Periods 2 and 3 together repeat only every 6 steps, beyond the four states kept.
    for (int k = 0; k < 8; ++k) v = h.add(state(k, false));
    EXPECT_EQ(v.wandering, 0);
    EXPECT_FALSE(v.cycles);
    StateHistory two;
    for (int k = 0; k < 6; ++k) {
        MatX3 x = MatX3::Zero(3, 3);
        x(0, 0) = (k % 2) * 1e-3;
        x(1, 1) = (k % 2) * 2e-3;
        v = two.add(x);
    }
    EXPECT_TRUE(v.cycles);
    EXPECT_EQ(v.wandering, 0);
}

}  // namespace
}  // namespace bcid::registration
