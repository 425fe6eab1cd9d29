// Tests of point-cloud normals: accuracy on spheres and boxes, outward signs on convex and
// non-convex clouds, partial views oriented against reference normals, given-normal checks.
#include <bcid/geometry/point_normals.hpp>

#include <bcid/core/error.hpp>
#include <bcid/geometry/vertex_normals.hpp>
#include <support/surface_meshes.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>

namespace bcid::geometry {
namespace point_normals_test {
namespace {

// PCA fits the plane through the centroid of a neighbourhood: on a curved surface its normal is
// that of the centroid, which random sampling (or an open rim) moves off the point.
constexpr double kMaxAngleDeg = 5.0;    // worst PCA normal of a smooth, randomly sampled cloud
constexpr double kMeanAngleDeg = 1.5;   // mean PCA normal error there
constexpr double kRimAngleDeg = 10.0;   // worst on the rim of an open cloud (one-sided neighbours)
constexpr double kFlatAngleDeg = 1e-6;  // points on a plane, away from its edges

double angle_deg(const Vec3& a, const Vec3& b) {
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 /
           std::numbers::pi;
}

// `n` uniform random points on the sphere of radius `radius` about `centre`, and the outward
// normals.
std::pair<MatX3, MatX3> sphere_cloud(Index n, double radius, const Vec3& centre,
                                     std::mt19937& rng) {
    std::normal_distribution<double> gauss;
    MatX3 points(n, 3), normals(n, 3);
    for (Index i = 0; i < n; ++i) {
        const Vec3 d = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
        normals.row(i) = d.transpose();
        points.row(i) = (centre + radius * d).transpose();
    }
    return {points, normals};
}

struct AngleStats {
    double mean = 0.0;
    double max = 0.0;
    Index inward = 0;  // estimates opposing the truth
};

AngleStats compare(const MatX3& estimate, const MatX3& truth) {
    AngleStats s;
    for (Index i = 0; i < truth.rows(); ++i) {
        const double a = angle_deg(estimate.row(i), truth.row(i));
        s.mean += a / static_cast<double>(truth.rows());
        s.max = std::max(s.max, a);
        s.inward += a > 90.0 ? 1 : 0;
    }
    return s;
}

TEST(PointNormals, SphereCloudNormalsAreRadialAndOutward) {
    std::mt19937 rng{0};
    const auto [points, truth] = sphere_cloud(3000, 0.04, Vec3(0.3, -0.2, 1.5), rng);
    const PointNormals result = estimate_normals(points);
    EXPECT_EQ(result.components, 1);
    const AngleStats s = compare(result.normals, truth);
    EXPECT_EQ(s.inward, 0);
    EXPECT_LT(s.max, kMaxAngleDeg);
    EXPECT_LT(s.mean, kMeanAngleDeg);
    EXPECT_LE((result.normals.rowwise().norm().array() - 1.0).abs().maxCoeff(), 1e-12);
}

TEST(PointNormals, TorusCloudIsOutwardOnItsConcaveSideToo) {
    // The vertices of a torus: the inner half faces the axis, away from the centroid.
    const mesh::SurfaceMesh torus = test::torus(96, 32, 0.05, 0.02);
    const MatX3 truth = vertex_normals(torus.positions, torus.faces);
    const PointNormals result = estimate_normals(torus.positions);
    EXPECT_EQ(result.components, 1);
    const AngleStats s = compare(result.normals, truth);
    EXPECT_EQ(s.inward, 0);
    EXPECT_LT(s.max, kMaxAngleDeg);
}

TEST(PointNormals, BoxCloudHasExactFaceNormalsAwayFromItsEdges) {
    // The surface nodes of a 12 x 16 x 20 grid of 5 mm steps: six planar faces, sharp edges.
    constexpr double kStep = 0.005;
    const std::array<int, 3> steps{12, 16, 20};
    std::vector<Vec3> points, normals;  // normals: zero on edges and corners
    for (int x = 0; x <= steps[0]; ++x)
        for (int y = 0; y <= steps[1]; ++y)
            for (int z = 0; z <= steps[2]; ++z) {
                const std::array<int, 3> g{x, y, z};
                Vec3 n = Vec3::Zero();
                int bounds = 0;
                for (int k = 0; k < 3; ++k)
                    if (g[k] == 0 || g[k] == steps[k]) {
                        n[k] = g[k] == 0 ? -1.0 : 1.0;
                        ++bounds;
                    }
                if (bounds == 0) continue;
                points.push_back(kStep * Vec3(x, y, z));
                normals.push_back(bounds == 1 ? n : Vec3::Zero());
            }
    MatX3 cloud(static_cast<Index>(points.size()), 3);
    for (size_t i = 0; i < points.size(); ++i)
        cloud.row(static_cast<Index>(i)) = points[i].transpose();
    const PointNormals result = estimate_normals(cloud);
    EXPECT_EQ(result.components, 1);
    Index checked = 0;
    for (size_t i = 0; i < points.size(); ++i) {
        if (normals[i].isZero()) continue;
        // At least 3 steps from every edge of its face: all 12 neighbours lie on that face.
        bool interior = true;
        for (int k = 0; k < 3; ++k) {
            const double g = points[i][k] / kStep;
            if (normals[i][k] == 0.0 && (g < 2.5 || g > steps[static_cast<size_t>(k)] - 2.5))
                interior = false;
        }
        if (!interior) continue;
        EXPECT_LT(angle_deg(result.normals.row(static_cast<Index>(i)), normals[i]), kFlatAngleDeg)
            << "point " << i;
        ++checked;
    }
    EXPECT_EQ(checked, 2 * (7 * 11 + 7 * 15 + 11 * 15));
}

TEST(PointNormals, EachSeparateCloudIsAComponentSignedOutward) {
    std::mt19937 rng{0};
    const auto [a, na] = sphere_cloud(800, 0.02, Vec3(0, 0, 0), rng);
    const auto [b, nb] = sphere_cloud(800, 0.03, Vec3(0.2, 0, 0), rng);
    MatX3 points(1600, 3), truth(1600, 3);
    points << a, b;
    truth << na, nb;
    const PointNormals result = estimate_normals(points);
    EXPECT_EQ(result.components, 2);
    EXPECT_EQ(result.component[0], 0);
    EXPECT_EQ(result.component[800], 1);
    EXPECT_EQ(compare(result.normals, truth).inward, 0);
}

TEST(PointNormals, HemisphereFollowsTheReferenceNormals) {
    // A partial view: the upper half of a sphere cloud; the reference is the full icosphere
    // slightly larger and shifted (an aligned but imperfect source surface).
    std::mt19937 rng{0};
    auto [all, all_normals] = sphere_cloud(3000, 0.04, Vec3::Zero(), rng);
    MatX3 points(0, 3), truth(0, 3);
    for (Index i = 0; i < all.rows(); ++i)
        if (all(i, 2) > 0.0) {
            points.conservativeResize(points.rows() + 1, 3);
            truth.conservativeResize(truth.rows() + 1, 3);
            points.row(points.rows() - 1) = all.row(i);
            truth.row(truth.rows() - 1) = all_normals.row(i);
        }
    mesh::SurfaceMesh reference = test::icosphere(3, 0.043);
    reference.positions.rowwise() += Vec3(0.002, -0.001, 0.001).transpose();
    const MatX3 reference_normals = vertex_normals(reference.positions, reference.faces);
    const PointNormals outward = estimate_normals(points, reference.positions, reference_normals);
    EXPECT_EQ(outward.components, 1);
    EXPECT_EQ(compare(outward.normals, truth).inward, 0);
    EXPECT_LT(compare(outward.normals, truth).max, kRimAngleDeg);
    for (Index i = 0; i < points.rows(); ++i)
        if (points(i, 2) > 0.01) {  // two spacings above the rim
            EXPECT_LT(angle_deg(outward.normals.row(i), truth.row(i)), kMaxAngleDeg)
                << "point " << i;
        }
    // The sign is the reference's: reversed reference normals give inward normals.
    const PointNormals inward = estimate_normals(points, reference.positions, -reference_normals);
    EXPECT_EQ(compare(inward.normals, truth).inward, points.rows());
}

TEST(PointNormals, AThinPartCrossedByThePropagationIsSignedPointByPoint) {
    // A coarse cloud of a thin organ: a flat ellipsoid 80 x 40 x 4 mm sampled every 6 mm or
    // so, thinner than its spacing. The propagation along the k-NN tree crosses from one face to
    // the other at the rim and turns whole regions inwards, which one sign per component cannot
    // undo; the reference (a finer sampling of the same shape, shifted by a millimetre) signs
    // them point by point. Only a few rim points, whose PCA normals are ambiguous, stay inward.
    const Vec3 semi(0.04, 0.02, 0.002);
    const auto [cloud, truth] = test::ellipsoid(2, semi);
    mesh::SurfaceMesh reference = test::ellipsoid(4, semi).first;
    const MatX3 reference_normals = vertex_normals(reference.positions, reference.faces);
    reference.positions.rowwise() += Vec3(0.001, -0.0005, 0.0).transpose();
    PointNormalOptions o;
    o.neighbours = 8;
    const PointNormals result = estimate_normals(cloud.positions, reference.positions, reference_normals, o);
    EXPECT_EQ(result.signed_per_point, 1);
    EXPECT_LE(compare(result.normals, truth).inward, truth.rows() / 20);
    // One sign per component, as before, leaves a region inwards.
    const PointNormals propagated = estimate_normals(cloud.positions, o);
    EXPECT_GT(compare(propagated.normals, truth).inward, truth.rows() / 10);
}

TEST(PointNormals, ReferenceSignsOrientSurfaceComponents) {
    // Two components (face centroids of two spheres), the second one inside out.
    const mesh::SurfaceMesh s = test::icosphere(2, 0.02);
    MatX3 centroids(2 * s.num_faces(), 3), normals(2 * s.num_faces(), 3);
    VecXi component(2 * s.num_faces());
    const std::vector<Vec3> face = face_normals(s.positions, s.faces);
    for (Index f = 0; f < s.num_faces(); ++f) {
        const Vec3 c = (s.positions.row(s.faces(f, 0)) + s.positions.row(s.faces(f, 1)) +
                        s.positions.row(s.faces(f, 2)))
                           .transpose() /
                       3.0;
        centroids.row(f) = c.transpose();
        centroids.row(s.num_faces() + f) = (c + Vec3(0.1, 0, 0)).transpose();
        normals.row(f) = face[static_cast<size_t>(f)].transpose();
        normals.row(s.num_faces() + f) = -face[static_cast<size_t>(f)].transpose();
        component[f] = 0;
        component[s.num_faces() + f] = 1;
    }
    const std::vector<int> signs =
        reference_signs(centroids, normals, component, 2, centroids, normals);
    EXPECT_EQ(signs, (std::vector<int>{1, 1}));  // agrees with itself
    MatX3 outward = normals;
    outward.bottomRows(s.num_faces()) *= -1.0;
    EXPECT_EQ(reference_signs(centroids, normals, component, 2, centroids, outward),
              (std::vector<int>{1, -1}));
    EXPECT_THROW((void)reference_signs(centroids, normals, component, 2, centroids, MatX3(3, 3)),
                 Error);
}

TEST(PointNormals, CheckGivenNormalsFindsTheFlippedOnes) {
    std::mt19937 rng{0};
    auto [points, normals] = sphere_cloud(1500, 0.04, Vec3::Zero(), rng);
    const std::vector<Index> flipped{3, 17, 256, 1024, 1499};
    for (const Index i : flipped) normals.row(i) *= -1.0;
    const NormalDisagreement check = check_given_normals(points, normals);
    EXPECT_EQ(check.points, 1500);
    EXPECT_EQ(check.disagreeing, flipped);
    // All reversed: the majority sets the sign, and the same points disagree.
    EXPECT_EQ(check_given_normals(points, -normals.eval()).disagreeing, flipped);
    EXPECT_THROW((void)check_given_normals(points, normals.topRows(10)), Error);
}

TEST(PointNormals, SmallCloudsClampKAndTooSmallOnesAreRefused) {
    std::mt19937 rng{0};
    const auto [points, truth] = sphere_cloud(10, 0.04, Vec3::Zero(), rng);
    const PointNormals result = estimate_normals(points);  // k = 12 clamped to 9
    EXPECT_EQ(result.normals.rows(), 10);
    EXPECT_EQ(result.components, 1);
    EXPECT_THROW((void)estimate_normals(points.topRows(2)), Error);
}

}  // namespace
}  // namespace point_normals_test
}  // namespace bcid::geometry
