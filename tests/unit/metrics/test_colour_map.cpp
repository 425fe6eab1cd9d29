// Tests of colour_map: viridis end points, clamping, brightness increasing along the map.
#include <bcid/metrics/colour_map.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace bcid::metrics {
namespace {

double luminance(Rgb c) {
    return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
}

TEST(FigureColourMap, EndsClampingAndMonotoneLuminance) {
    const Rgb lo = viridis(0.0), hi = viridis(1.0);
    EXPECT_EQ(lo.r, 68);
    EXPECT_EQ(lo.g, 1);
    EXPECT_EQ(lo.b, 84);
    EXPECT_EQ(hi.r, 253);
    EXPECT_EQ(hi.g, 231);
    EXPECT_EQ(hi.b, 37);
    EXPECT_EQ(viridis(-3.0).g, lo.g);
    EXPECT_EQ(viridis(7.0).g, hi.g);
    EXPECT_EQ(viridis(std::nan("")).r, 128);
    for (int k = 0; k < 100; ++k)
        EXPECT_LT(luminance(viridis(k / 100.0)), luminance(viridis((k + 1) / 100.0)));
}

}  // namespace
}  // namespace bcid::metrics
