// Tests of surface_from_labels: an ellipsoid on an oblique grid within half a voxel of the
// analytic surface, closed and outward; decimation; a label touching the border; errors.
#include <bcid/core/error.hpp>
#include <bcid/imaging/surface_from_labels.hpp>
#include <bcid/mesh/surface_mesh.hpp>

#include "imaging_test_support.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace bcid::imaging::test {
namespace {

const Vec3 kAxes(0.012, 0.009, 0.007);  // semi-axes (m)
const Mat3 kFrame = rotation(35.0, Vec3(1, 1, 0));

// First-order distance of x to the ellipsoid about c with axes kAxes in frame kFrame.
double ellipsoid_distance(const Vec3& x, const Vec3& c) {
    const Vec3 q = kFrame.transpose() * (x - c);
    const double f = q.cwiseQuotient(kAxes).squaredNorm() - 1.0;
    const Vec3 grad = 2.0 * q.cwiseQuotient(kAxes.cwiseProduct(kAxes));
    return std::abs(f) / grad.norm();
}

Image3 ellipsoid_labels(const Vec3& spacing, const Mat3& direction) {
    Image3 grid = image_of({40, 36, 32}, Vec3(0.003, -0.004, 0.002), spacing, direction,
                           [](const Vec3&) { return 0.0f; });
    const Vec3 c = grid_centre(grid);
    return image_of(grid.size, grid.origin, grid.spacing, grid.direction, [&](const Vec3& x) {
        return (kFrame.transpose() * (x - c)).cwiseQuotient(kAxes).squaredNorm() <= 1.0 ? 4.0f : 1.0f;
    });
}

TEST(SurfaceFromLabels, EllipsoidOnAnObliqueGridWithinHalfAVoxel) {
    const Vec3 spacing(0.0007, 0.0008, 0.0009);
    const Image3 labels = ellipsoid_labels(spacing, rotation(20.0, Vec3(0, 1, 2)));
    LabelSurfaceReport report;
    const mesh::SurfaceMesh s = surface_from_labels(labels, 4, {}, "ellipsoid.nii.gz", &report);
    const Vec3 c = grid_centre(labels);
    double worst = 0.0, mean = 0.0;
    for (Index v = 0; v < s.num_vertices(); ++v) {
        const double d = ellipsoid_distance(s.positions.row(v).transpose(), c);
        worst = std::max(worst, d);
        mean += d / static_cast<double>(s.num_vertices());
    }
    EXPECT_LT(worst, 0.5 * spacing.minCoeff()) << "mean " << mean;
    EXPECT_NO_THROW(mesh::check_closed_manifold(s, "surface"));
    const double exact = 4.0 / 3.0 * std::numbers::pi * kAxes.prod();
    EXPECT_GT(mesh::enclosed_volume(s), 0.0);  // outward
    EXPECT_NEAR(report.volume, exact, 0.03 * exact);
    EXPECT_EQ(report.components, 1);
}

TEST(SurfaceFromLabels, MirroredGridStaysOutward) {
    Mat3 mirror = rotation(10.0, Vec3(1, 0, 0));
    mirror.col(0) *= -1.0;
    const Image3 labels = ellipsoid_labels(Vec3::Constant(0.0008), mirror);
    const mesh::SurfaceMesh s = surface_from_labels(labels, 4, {}, "mirrored");
    EXPECT_GT(mesh::enclosed_volume(s), 0.0);
}

TEST(SurfaceFromLabels, DecimatesToATargetAndClosesAtTheBorder) {
    const Image3 labels = ellipsoid_labels(Vec3::Constant(0.0008), Mat3::Identity());
    LabelSurfaceOptions options;
    options.target_triangles = 800;
    const mesh::SurfaceMesh s = surface_from_labels(labels, 4, options, "decimated");
    EXPECT_NEAR(static_cast<double>(s.num_faces()), 800.0, 80.0);
    EXPECT_NO_THROW(mesh::check_closed_manifold(s, "decimated"));
    // Label 1 fills the grid to its border: still a closed surface.
    const mesh::SurfaceMesh outer = surface_from_labels(labels, 1, {}, "outer");
    EXPECT_NO_THROW(mesh::check_closed_manifold(outer, "outer"));
}

TEST(SurfaceFromLabels, AbsentLabelAndBadOptionsAreErrors) {
    const Image3 labels = ellipsoid_labels(Vec3::Constant(0.0008), Mat3::Identity());
    std::string m = error_of([&] { (void)surface_from_labels(labels, 7, {}, "seg.nrrd"); });
    EXPECT_NE(m.find("seg.nrrd: label 7 is absent (labels present: 1, 4)"), std::string::npos) << m;
    LabelSurfaceOptions bad;
    bad.pass_band = 2.5;
    m = error_of([&] { (void)surface_from_labels(labels, 4, bad, "seg.nrrd"); });
    EXPECT_NE(m.find("pass band"), std::string::npos) << m;
}

}  // namespace
}  // namespace bcid::imaging::test
