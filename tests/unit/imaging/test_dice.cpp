// Tests of dice: an image with itself, a shifted copy against the analytic overlap, labels, errors.
#include <bcid/core/error.hpp>
#include <bcid/imaging/dice.hpp>

#include "imaging_test_support.hpp"

#include <gtest/gtest.h>

namespace bcid::imaging::test {
namespace {

// On a 32^3 grid: the voxels [lo, lo + 20) x [4, 24) x [4, 24) labelled `label`, the rest of the
// block [0, 30)^3 labelled 1, 0 beyond.
Image3 box(Index lo, float label) {
    Image3 image = image_of({32, 32, 32}, Vec3::Zero(), Vec3::Constant(0.001), rotation(10, Vec3(0, 0, 1)),
                            [](const Vec3&) { return 0.0f; });
    for (Index k = 0; k < 32; ++k)
        for (Index j = 0; j < 32; ++j)
            for (Index i = 0; i < 32; ++i) {
                float& v = image.values[static_cast<std::size_t>(image.linear_index(i, j, k))];
                if (i >= lo && i < lo + 20 && j >= 4 && j < 24 && k >= 4 && k < 24) v = label;
                else if (i < 30 && j < 30 && k < 30) v = 1.0f;
            }
    return image;
}

TEST(Dice, ItselfIsOneAndAShiftedCopyMatchesTheOverlap) {
    const Image3 a = box(2, 5.0f);
    EXPECT_EQ(dice(a, "a", a, "a", 5).dice, 1.0);
    // Shifted by 5 voxels: overlap 15 x 20 x 20 of 20 x 20 x 20 each.
    const DiceResult r = dice(a, "a", box(7, 5.0f), "b", 5);
    EXPECT_EQ(r.a, 8000);
    EXPECT_EQ(r.b, 8000);
    EXPECT_EQ(r.both, 6000);
    EXPECT_DOUBLE_EQ(r.dice, 0.75);
    // Without a label: every non-zero voxel (the 30^3 block) in both.
    EXPECT_DOUBLE_EQ(dice(a, "a", box(7, 5.0f), "b").dice, 1.0);
}

TEST(Dice, ErrorsNameBothImages) {
    const Image3 a = box(2, 5.0f);
    Image3 b = a;
    b.spacing.z() = 0.0011;
    std::string m = error_of([&] { (void)dice(a, "a.nii", b, "b.nii", 5); });
    EXPECT_NE(m.find("a.nii and b.nii: the grids differ"), std::string::npos) << m;
    m = error_of([&] { (void)dice(a, "a.nii", a, "b.nii", 9); });
    EXPECT_NE(m.find("label 9 is in neither image"), std::string::npos) << m;
}

}  // namespace
}  // namespace bcid::imaging::test
