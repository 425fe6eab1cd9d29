#include <bcid/geometry/closest_point.hpp>

#include <gtest/gtest.h>

#include <array>
#include <random>

#include "support/brute_force_minimum.hpp"

namespace bcid::geometry {
namespace closest_point_test {
namespace {

constexpr double kExactTol = 1e-12;  // m, for triangles of size ~1
constexpr double kMatchTol = 1e-6;   // m: Newton vs brute force, 1e-6 of the edge length
constexpr double kSampleSlack = 1e-15;
constexpr int kQueries = 200;

const Vec3 kP0(0, 0, 0), kP1(1, 0, 0), kP2(0, 1, 0);

Vec3 random_vector(std::mt19937& rng, double scale) {
    std::uniform_real_distribution<double> u(-scale, scale);
    return {u(rng), u(rng), u(rng)};
}

TEST(ClosestPointOnTriangle, EachRegionGivesItsFeature) {
    struct Case {
        Vec3 q, w;
    };
    const Case cases[] = {
        {{-1, -1, 0.5}, {1, 0, 0}},         // vertex 0
        {{2, -0.5, -1}, {0, 1, 0}},         // vertex 1
        {{-0.5, 3, 0}, {0, 0, 1}},          // vertex 2
        {{0.25, -1, 2}, {0.75, 0.25, 0}},   // edge 01
        {{-2, 0.5, 0}, {0.5, 0, 0.5}},      // edge 02
        {{1, 1, 0.3}, {0, 0.5, 0.5}},       // edge 12
        {{0.2, 0.3, -4}, {0.5, 0.2, 0.3}},  // face
    };
    for (const Case& c : cases) {
        const TriangleClosestPoint r = closest_point_on_triangle(c.q, kP0, kP1, kP2);
        EXPECT_LT((r.barycentric - c.w).norm(), kExactTol) << c.q.transpose();
        const Vec3 x = c.w[0] * kP0 + c.w[1] * kP1 + c.w[2] * kP2;
        EXPECT_LT((r.point - x).norm(), kExactTol);
        EXPECT_NEAR(r.squared_distance, (c.q - x).squaredNorm(), kExactTol);
        // Edge and vertex features carry exact zeros.
        for (int a = 0; a < 3; ++a)
            if (c.w[a] == 0.0) {
                EXPECT_EQ(r.barycentric[a], 0.0);
            }
    }
}

TEST(ClosestPointOnTriangle, IsNoFartherThanAnySample) {
    std::mt19937 rng{0};
    const Vec3 p0(0.1, -0.2, 0.3), p1(1.2, 0.1, -0.1), p2(0.2, 0.8, 0.4);
    for (int i = 0; i < kQueries; ++i) {
        const Vec3 q = (p0 + p1 + p2) / 3 + random_vector(rng, 1.5);
        const TriangleClosestPoint r = closest_point_on_triangle(q, p0, p1, p2);
        EXPECT_NEAR(r.barycentric.sum(), 1.0, kExactTol);
        EXPECT_GE(r.barycentric.minCoeff(), 0.0);
        const auto f = [&](const Vec3& w) {
            return (w[0] * p0 + w[1] * p1 + w[2] * p2 - q).squaredNorm();
        };
        const test::BarycentricMinimum best = test::brute_force_minimum(f);
        EXPECT_LE(r.squared_distance, best.value + kSampleSlack);
        EXPECT_LT((r.point - (best.w[0] * p0 + best.w[1] * p1 + best.w[2] * p2)).norm(), kMatchTol);
    }
}

// A curved patch of size ~1 (vertex normals tilted ~30 degrees outward, like a sphere cap).
PnPatch curved_patch() {
    const Vec3 c = (kP0 + kP1 + kP2) / 3;
    const auto n = [&](const Vec3& p) { return (Vec3::UnitZ() + 0.6 * (p - c)).normalized(); };
    return pn_patch(kP0, kP1, kP2, n(kP0), n(kP1), n(kP2));
}

// Queries around the patch: above, below, and beyond every edge and vertex.
std::vector<Vec3> queries_around(std::mt19937& rng) {
    std::vector<Vec3> q;
    std::uniform_real_distribution<double> u(-0.6, 1.4), h(-0.8, 0.8);
    for (int i = 0; i < kQueries; ++i) q.emplace_back(u(rng), u(rng), h(rng));
    return q;
}

test::BarycentricMinimum patch_brute_force(const PnPatch& patch, const Vec3& q) {
    return test::brute_force_minimum(
        [&](const Vec3& w) { return (patch_position(patch, w) - q).squaredNorm(); });
}

TEST(ClosestPointOnPatch, MatchesBruteForceEverywhere) {
    std::mt19937 rng{1};
    const PnPatch patch = curved_patch();
    int on_boundary = 0;
    for (const Vec3& q : queries_around(rng)) {
        const TriangleClosestPoint flat = closest_point_on_triangle(q, kP0, kP1, kP2);
        const PatchClosestPoint r = closest_point_on_patch(patch, q, flat.barycentric);
        EXPECT_TRUE(r.converged);
        EXPECT_FALSE(r.used_fallback);
        EXPECT_LE(r.iterations, 12);
        const test::BarycentricMinimum best = patch_brute_force(patch, q);
        EXPECT_LE(r.squared_distance, best.value + kSampleSlack) << q.transpose();
        EXPECT_LT((r.point - patch_position(patch, best.w)).norm(), kMatchTol) << q.transpose();
        EXPECT_LT((r.point - patch_position(patch, r.barycentric)).norm(), kExactTol);
        EXPECT_NEAR(r.barycentric.sum(), 1.0, kExactTol);
        EXPECT_GE(r.barycentric.minCoeff(), 0.0);
        on_boundary += r.barycentric.minCoeff() == 0.0;
    }
    EXPECT_GT(on_boundary, kQueries / 4);  // the sweep exercised the edge and vertex clamping
}

TEST(ClosestPointOnPatch, ClampsOntoEdgesAndVerticesExactly) {
    const PnPatch patch = curved_patch();
    // Far beyond vertex 1 along its outward diagonal, and beyond the middle of edge 12.
    const PatchClosestPoint v = closest_point_on_patch(patch, Vec3(3, -2, 0), Vec3(1, 1, 1) / 3);
    EXPECT_EQ(v.barycentric, Vec3(0, 1, 0));
    const PatchClosestPoint e = closest_point_on_patch(patch, Vec3(2, 2, 0), Vec3(1, 1, 1) / 3);
    EXPECT_EQ(e.barycentric[0], 0.0);
    EXPECT_GT(std::min(e.barycentric[1], e.barycentric[2]), 0.1);
}

TEST(ClosestPointOnPatch, FlatPatchMatchesTheLinearTriangle) {
    std::mt19937 rng{2};
    const Vec3 n = Vec3::UnitZ();
    const PnPatch flat_patch = pn_patch(kP0, kP1, kP2, n, n, n);
    for (const Vec3& q : queries_around(rng)) {
        const TriangleClosestPoint t = closest_point_on_triangle(q, kP0, kP1, kP2);
        const PatchClosestPoint r = closest_point_on_patch(flat_patch, q, Vec3(1, 1, 1) / 3);
        EXPECT_LT((r.point - t.point).norm(), kExactTol) << q.transpose();
        EXPECT_LT((r.barycentric - t.barycentric).norm(), kExactTol);
    }
}

TEST(ClosestPointOnPatch, FallbackRecoversWhenNewtonIsCutShort) {
    std::mt19937 rng{3};
    const PnPatch patch = curved_patch();
    PatchNewtonOptions options;
    options.max_iterations = 1;
    int fallbacks = 0;
    for (const Vec3& q : queries_around(rng)) {
        const PatchClosestPoint r = closest_point_on_patch(patch, q, Vec3(1, 0, 0), options);
        fallbacks += r.used_fallback;
        EXPECT_TRUE(r.converged);
        const test::BarycentricMinimum best = patch_brute_force(patch, q);
        EXPECT_LT((r.point - patch_position(patch, best.w)).norm(), kMatchTol) << q.transpose();
    }
    EXPECT_GT(fallbacks, kQueries / 2);
}

TEST(ClosestPointOnPatch, NeverWorseThanItsStart) {
    std::mt19937 rng{4};
    const PnPatch patch = curved_patch();
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (const Vec3& q : queries_around(rng)) {
        Vec3 start(u(rng), u(rng), u(rng));
        start /= start.sum();
        const PatchClosestPoint r = closest_point_on_patch(patch, q, start);
        EXPECT_LE(r.squared_distance,
                  (patch_position(patch, start) - q).squaredNorm() + kSampleSlack);
    }
}

}  // namespace
}  // namespace closest_point_test
}  // namespace bcid::geometry
