#include <bcid/core/units.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

namespace bcid {
namespace {

TEST(Units, ParseAndConvert) {
    EXPECT_DOUBLE_EQ(metres_per(parse_length_unit("cm")), 0.01);
    EXPECT_DOUBLE_EQ(metres_per(parse_length_unit("mm")), 0.001);
    EXPECT_DOUBLE_EQ(metres_per(parse_length_unit("m")), 1.0);
    EXPECT_EQ(to_string(LengthUnit::Centimetre), "cm");
    EXPECT_THROW(parse_length_unit("inch"), Error);
}

}  // namespace
}  // namespace bcid
