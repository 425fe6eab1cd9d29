// Trimmed point-to-plane ICP: exact recovery in few passes, descent, outliers, directions the
// surface leaves free.
#include <bcid/registration/rigid_icp.hpp>

#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/mesh/extract_boundary.hpp>

#include "support/surface_meshes.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <limits>
#include <numbers>

namespace bcid::registration {
namespace rigid_icp_test {
namespace {

constexpr double kExact = 1e-10;  // of the size

geometry::PnSurface flat_surface(const mesh::SurfaceMesh& s) {
    geometry::PnSurfaceOptions o;
    o.kind = geometry::SurfaceKind::Flat;
    return {s.positions, s.faces, o};
}

mesh::SurfaceMesh beam_surface() {
    const mesh::TetMesh m = mesh::make_paper_beam();
    return mesh::extract_boundary(m.tets, m.num_nodes()).compact(m.rest_positions);
}

double diagonal(const MatX3& p) {
    return (p.colwise().maxCoeff() - p.colwise().minCoeff()).norm();
}

RigidTransform small_motion() {
    return {Eigen::AngleAxisd(10.0 * std::numbers::pi / 180.0, Vec3(1, 2, 3).normalized())
                .toRotationMatrix(),
            Vec3(0.002, -0.001, 0.003)};
}

// The centroid-matching start, identity rotation.
RigidTransform centroid_start(const MatX3& points, const MatX3& onto) {
    return {Mat3::Identity(), (onto.colwise().mean() - points.colwise().mean()).transpose()};
}

// From 10 degrees off, the beam's own surface is found to rounding in a few passes: the
// point-to-point ICP with Kabsch fits (the former align_rigidly) took 60 from the same start.
TEST(RigidIcp, RecoversASmallMotionInAFewPasses) {
    const mesh::SurfaceMesh beam = beam_surface();
    const geometry::PnSurface surface = flat_surface(beam);
    const double size = diagonal(beam.positions);
    const MatX3 target = small_motion().apply(beam.positions);
    const IcpResult r =
        refine_rigidly(target, surface, centroid_start(target, beam.positions), size);
    EXPECT_TRUE(r.converged);
    EXPECT_LE(r.iterations, 10);
    EXPECT_LT(r.rms, kExact * size);
    EXPECT_LT((r.transform.apply(target) - beam.positions).cwiseAbs().maxCoeff(), kExact * size);
}

// Each pass may only lower the score: capping the passes at 1, 2, ... gives non-increasing RMS.
TEST(RigidIcp, EveryAcceptedStepLowersTheScore) {
    const mesh::SurfaceMesh beam = beam_surface();
    const geometry::PnSurface surface = flat_surface(beam);
    const double size = diagonal(beam.positions);
    const RigidTransform far{Eigen::AngleAxisd(1.0, Vec3(0, 1, 1).normalized()).toRotationMatrix(),
                             Vec3::Zero()};
    const MatX3 target = far.apply(beam.positions);
    double previous = std::numeric_limits<double>::infinity();
    for (Index cap = 1; cap <= 30; ++cap) {
        IcpOptions o;
        o.max_iterations = cap;
        const IcpResult r =
            refine_rigidly(target, surface, centroid_start(target, beam.positions), size, o);
        EXPECT_LE(r.rms, previous) << cap;
        EXPECT_TRUE(r.converged || r.iterations == cap) << cap;
        previous = r.rms;
    }
}

// A tenth of the points far off the surface: the trimmed fit (keep 0.9) ignores them and is
// exact; the least-squares fit (keep 1) is pulled away.
TEST(RigidIcp, TrimmingIgnoresOutliers) {
    const mesh::SurfaceMesh beam = beam_surface();
    const geometry::PnSurface surface = flat_surface(beam);
    const double size = diagonal(beam.positions);
    MatX3 target = small_motion().apply(beam.positions);
    for (Index i = 0; i < target.rows(); i += 12)
        target.row(i) += Eigen::RowVector3d(0.01, 0.0, 0.0);
    IcpOptions trimmed;
    trimmed.keep_fraction = 0.9;
    const RigidTransform start = centroid_start(target, beam.positions);
    const IcpResult t = refine_rigidly(target, surface, start, size, trimmed);
    const IcpResult all = refine_rigidly(target, surface, start, size);
    const RigidTransform truth = small_motion().inverse();
    EXPECT_LT((t.transform.rotation - truth.rotation).norm(), 1e-8);
    EXPECT_LT((t.transform.translation - truth.translation).norm(), kExact * size * 10);
    EXPECT_GT((all.transform.translation - truth.translation).norm(), 1e-4);
    EXPECT_LT(t.rms, kExact * size);
}

// Points over the beam's top face, 1 mm above it: the surface fixes their height and tilt, not
// their slide along the face or their turn about its normal, where the normal equations are
// singular. The damped steps move them straight down onto the face and leave the free
// directions alone.
TEST(RigidIcp, DirectionsTheSurfaceDoesNotFixStayPut) {
    const mesh::SurfaceMesh beam = beam_surface();
    const geometry::PnSurface surface = flat_surface(beam);
    MatX3 points(60, 3);
    for (Index i = 0; i < 6; ++i)
        for (Index k = 0; k < 10; ++k)
            points.row(10 * i + k) << 0.002 + 0.001 * i, 0.011, 0.01 + 0.004 * k;
    const IcpResult r = refine_rigidly(points, surface, RigidTransform{}, diagonal(beam.positions));
    EXPECT_TRUE(r.converged);
    EXPECT_LE(r.iterations, 10);
    EXPECT_LT(r.rms, 1e-12);
    MatX3 expected = points;
    expected.col(1).setConstant(0.01);
    EXPECT_LT((r.transform.apply(points) - expected).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(RigidIcp, TrimmedRmsDistance) {
    const mesh::SurfaceMesh sphere = test::icosphere(2, 1.0);
    const geometry::PnSurface surface = flat_surface(sphere);
    MatX3 points(4, 3);
    // Four points on the vertices, one of them lifted 3 m off: all (RMS sqrt(9 / 4)), or the
    // closest three (zero).
    for (Index i = 0; i < 4; ++i) points.row(i) = sphere.positions.row(i);
    points.row(3) *= 4.0;
    EXPECT_NEAR(trimmed_rms_distance(points, surface, 1.0), 1.5, 1e-12);
    EXPECT_NEAR(trimmed_rms_distance(points, surface, 0.75), 0.0, 1e-12);
}

}  // namespace
}  // namespace rigid_icp_test
}  // namespace bcid::registration
