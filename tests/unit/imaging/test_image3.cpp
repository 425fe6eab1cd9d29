// Tests of image3: grid transforms, sampling, grid comparison and checks.
#include <bcid/core/error.hpp>
#include <bcid/imaging/image3.hpp>

#include "imaging_test_support.hpp"

#include <gtest/gtest.h>

namespace bcid::imaging::test {
namespace {

const Mat3 kOblique = rotation(30.0, Vec3(1, 2, 3));

TEST(Image3, GridTransformMapsIndicesToWorldAndBack) {
    const Image3 image = image_of({4, 5, 6}, Vec3(0.01, -0.02, 0.03), Vec3(0.001, 0.002, 0.0005),
                                  kOblique, [](const Vec3&) { return 0.0f; });
    const GridTransform grid(image);
    const Vec3 ijk(1.5, 2.0, 4.25);
    const Vec3 x = grid.world(ijk);
    const Vec3 expected = image.origin + kOblique * Vec3(1.5 * 0.001, 2.0 * 0.002, 4.25 * 0.0005);
    EXPECT_LE((x - expected).norm(), 1e-15);
    EXPECT_LE((grid.index(x) - ijk).norm(), 1e-12);
    EXPECT_NEAR(image.voxel_volume(), 1e-9, 1e-21);
}

TEST(Image3, LinearSamplingIsExactForAffineValues) {
    // Trilinear interpolation reproduces a function that is affine in the indices.
    Image3 image = image_of({5, 4, 3}, Vec3::Zero(), Vec3::Ones(), Mat3::Identity(),
                            [](const Vec3& x) { return static_cast<float>(1 + 2 * x.x() - x.y() + 3 * x.z()); });
    for (const Vec3& ijk : {Vec3(0.3, 1.7, 0.2), Vec3(4.0, 3.0, 2.0), Vec3(2.5, 0.0, 1.5)})
        EXPECT_NEAR(sample_linear(image, ijk, -1.0f), 1 + 2 * ijk.x() - ijk.y() + 3 * ijk.z(), 1e-5);
    // Within half a voxel past the outermost centres the border value extends, as with nearest.
    EXPECT_NEAR(sample_linear(image, Vec3(4.4, 1, 1), -1.0f), 1 + 2 * 4.0 - 1 + 3, 1e-5);
    EXPECT_NEAR(sample_linear(image, Vec3(-0.4, 1, 1), -1.0f), 1 + 0.0 - 1 + 3, 1e-5);
    EXPECT_EQ(sample_linear(image, Vec3(4.51, 1, 1), -1.0f), -1.0f);
    EXPECT_EQ(sample_linear(image, Vec3(-0.51, 1, 1), -1.0f), -1.0f);
    EXPECT_EQ(sample_nearest(image, Vec3(4.4, 1, 1), -1.0f), image.at(4, 1, 1));
    EXPECT_EQ(sample_nearest(image, Vec3(1.4, 2.6, 0.5), -1.0f), image.at(1, 3, 1));
    EXPECT_EQ(sample_nearest(image, Vec3(4.6, 0, 0), -1.0f), -1.0f);
}

TEST(Image3, SameGridAndItsErrorNameWhatDiffers) {
    const Image3 a = image_of({3, 3, 3}, Vec3::Zero(), Vec3::Constant(0.001), Mat3::Identity(),
                              [](const Vec3&) { return 1.0f; });
    Image3 b = a;
    EXPECT_TRUE(same_grid(a, b));
    b.origin.x() += 1e-4;
    EXPECT_FALSE(same_grid(a, b));
    EXPECT_NE(error_of([&] { check_same_grid(a, "a.nii", b, "b.nii"); }).find("origin"), std::string::npos);
    // Single-precision rounding of a NIfTI's geometry (micrometres) is the same grid; a hundredth
    // of a voxel at a corner is not, whichever field moves it.
    b = a;
    b.origin += Vec3(2e-6, -1e-6, 1.5e-6);
    b.spacing.z() += 1e-9;
    EXPECT_TRUE(same_grid(a, b));
    b = a;
    b.spacing.y() += 0.006 * 0.001;  // the far corner moves by 2 x 0.006 voxels
    EXPECT_FALSE(same_grid(a, b));
    std::string spacing = error_of([&] { check_same_grid(a, "a.nii", b, "b.nii"); });
    EXPECT_NE(spacing.find("spacing (1, 1, 1) and (1, 1.006, 1) mm"), std::string::npos) << spacing;
    EXPECT_NE(spacing.find("voxel centres up to 0.012 mm apart"), std::string::npos) << spacing;
    b = a;
    b.direction = Eigen::AngleAxisd(0.003, Vec3::UnitZ()).toRotationMatrix();  // 0.0085 voxels at (2, 2, 2)
    EXPECT_TRUE(same_grid(a, b));
    b.direction = Eigen::AngleAxisd(0.01, Vec3::UnitZ()).toRotationMatrix();
    EXPECT_FALSE(same_grid(a, b));
    EXPECT_NE(error_of([&] { check_same_grid(a, "a.nii", b, "b.nii"); }).find("direction"), std::string::npos);
    b = a;
    b.size[2] = 4;
    b.values.resize(36);
    const std::string m = error_of([&] { check_same_grid(a, "a.nii", b, "b.nii"); });
    EXPECT_NE(m.find("a.nii and b.nii"), std::string::npos) << m;
    EXPECT_NE(m.find("3 x 3 x 4"), std::string::npos) << m;
}

TEST(Image3, ChecksRefuseBrokenImages) {
    Image3 image = image_of({2, 2, 2}, Vec3::Zero(), Vec3::Ones(), Mat3::Identity(),
                            [](const Vec3&) { return 0.0f; });
    Image3 bad = image;
    bad.spacing.y() = 0;
    EXPECT_NE(error_of([&] { check_image(bad, "x.mha"); }).find("spacing"), std::string::npos);
    bad = image;
    bad.direction.col(2) = bad.direction.col(1);
    EXPECT_NE(error_of([&] { check_image(bad, "x.mha"); }).find("singular"), std::string::npos);
    bad = image;
    bad.values[3] = std::numeric_limits<float>::quiet_NaN();
    EXPECT_NE(error_of([&] { check_image(bad, "x.mha"); }).find("voxel 3"), std::string::npos);
    bad = Image3{};
    EXPECT_NE(error_of([&] { check_image(bad, "x.mha"); }).find("empty"), std::string::npos);
}

}  // namespace
}  // namespace bcid::imaging::test
