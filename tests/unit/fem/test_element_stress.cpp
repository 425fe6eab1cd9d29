#include <bcid/fem/element_stress.hpp>

#include <gtest/gtest.h>

namespace bcid::fem {
namespace {

TEST(ElementStress, NodalMeanIsVolumeWeighted) {
    MatX4i tets(2, 4);
    tets << 0, 1, 2, 3, 1, 2, 3, 4;
    const VecX volumes = (VecX(2) << 1.0, 3.0).finished();
    const VecX values = (VecX(2) << 10.0, 20.0).finished();
    const VecX nodal = volume_weighted_nodal_mean(tets, volumes, values, 5);
    EXPECT_DOUBLE_EQ(nodal[0], 10.0);
    EXPECT_DOUBLE_EQ(nodal[4], 20.0);
    EXPECT_DOUBLE_EQ(nodal[1], (1.0 * 10.0 + 3.0 * 20.0) / 4.0);
}

}  // namespace
}  // namespace bcid::fem
