#include <bcid/geometry/pn_triangle.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

#include <array>
#include <random>

#include "support/finite_difference.hpp"

namespace bcid::geometry {
namespace pn_triangle_test {
namespace {

constexpr double kExactTol = 1e-12;  // identities that hold up to rounding (m or unit)
constexpr double kFdStep = 1e-6;
constexpr double kFdTol = 1e-7;        // relative, central differences of a cubic
constexpr double kLinearFdTol = 1e-8;  // relative, central differences of a linear map
constexpr int kTrials = 20;

// A random triangle of size ~1 with unit vertex normals tilted up to ~35 degrees off its face
// normal, as on a curved surface.
struct Triangle {
    std::array<Vec3, 3> p, n;
    [[nodiscard]] PnPatch patch() const { return pn_patch(p[0], p[1], p[2], n[0], n[1], n[2]); }
};

Vec3 random_vector(std::mt19937& rng, double scale) {
    std::uniform_real_distribution<double> u(-scale, scale);
    return {u(rng), u(rng), u(rng)};
}

Triangle random_triangle(std::mt19937& rng) {
    Triangle t;
    t.p = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.3, 0.9, 0)};
    for (Vec3& p : t.p) p += random_vector(rng, 0.2);
    const Vec3 face = (t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]).normalized();
    for (Vec3& n : t.n) n = (face + random_vector(rng, 0.4)).normalized();
    return t;
}

Vec3 random_barycentric(std::mt19937& rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Vec3 w(u(rng), u(rng), u(rng));
    return w / w.sum();
}

Vec3 flat_position(const Triangle& t, const Vec3& w) {
    return w[0] * t.p[0] + w[1] * t.p[1] + w[2] * t.p[2];
}

TEST(PnTriangle, InterpolatesItsVerticesAndTheirNormals) {
    std::mt19937 rng{0};
    for (int trial = 0; trial < kTrials; ++trial) {
        const Triangle t = random_triangle(rng);
        const PnPatch patch = t.patch();
        for (int a = 0; a < 3; ++a) {
            const Vec3 w = Vec3::Unit(a);
            EXPECT_LT((patch_position(patch, w) - t.p[a]).norm(), kExactTol);
            EXPECT_LT((patch_normal(patch, w) - t.n[a]).norm(), kExactTol);
            EXPECT_LT(
                (pn_quadratic_normal(t.p[0], t.p[1], t.p[2], t.n[0], t.n[1], t.n[2], w) - t.n[a])
                    .norm(),
                kExactTol);
        }
    }
}

TEST(PnTriangle, FaceNormalsGiveTheFlatTriangle) {
    std::mt19937 rng{1};
    Triangle t = random_triangle(rng);
    const Vec3 face = (t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]).normalized();
    t.n = {face, face, face};
    const PnPatch patch = t.patch();
    EXPECT_LT(patch_bulge(patch), kExactTol);
    for (int i = 0; i < kTrials; ++i) {
        const Vec3 w = random_barycentric(rng);
        EXPECT_LT((patch_position(patch, w) - flat_position(t, w)).norm(), kExactTol);
        EXPECT_LT((patch_normal(patch, w) - face).norm(), kExactTol);
    }
}

TEST(PnTriangle, EdgeCurveDependsOnlyOnTheEdge) {
    // Two patches sharing the edge (p0, p1), with different third vertices and normals.
    std::mt19937 rng{2};
    for (int trial = 0; trial < kTrials; ++trial) {
        const Triangle a = random_triangle(rng);
        Triangle b = random_triangle(rng);
        b.p[0] = a.p[0];  // b runs the shared edge the other way (p1 -> p0), as a neighbour does
        b.n[0] = a.n[0];
        b.p[2] = a.p[1];
        b.n[2] = a.n[1];
        b.p[1] = a.p[0] + a.p[1] - a.p[2] + random_vector(rng, 0.2);
        const PnPatch pa = a.patch(), pb = b.patch();
        for (int i = 0; i <= 10; ++i) {
            const double s = i / 10.0;
            const Vec3 wa(1 - s, s, 0), wb(1 - s, 0, s);
            EXPECT_LT((patch_position(pa, wa) - patch_position(pb, wb)).norm(), kExactTol);
            EXPECT_LT((pn_quadratic_normal(a.p[0], a.p[1], a.p[2], a.n[0], a.n[1], a.n[2], wa) -
                       pn_quadratic_normal(b.p[0], b.p[1], b.p[2], b.n[0], b.n[1], b.n[2], wb))
                          .norm(),
                      kExactTol);
        }
    }
}

TEST(PnTriangle, QuadraticNormalIsThePapersField) {
    // Vlachos et al. 2001, section 3.2, written out independently: n110 is n0 + n1 reflected
    // across the plane normal to the edge, and the field is sum n_ijk w^ijk without factors 2.
    std::mt19937 rng{6};
    const auto mid = [](const Vec3& pi, const Vec3& pj, const Vec3& ni, const Vec3& nj) {
        const Vec3 e = (pj - pi).normalized();
        const Vec3 s = ni + nj;
        return Vec3(s - 2.0 * s.dot(e) * e).normalized();
    };
    for (int trial = 0; trial < kTrials; ++trial) {
        const Triangle t = random_triangle(rng);
        const Vec3 w = random_barycentric(rng);
        const Vec3 n = t.n[0] * w[0] * w[0] + t.n[1] * w[1] * w[1] + t.n[2] * w[2] * w[2] +
                       mid(t.p[0], t.p[1], t.n[0], t.n[1]) * w[0] * w[1] +
                       mid(t.p[1], t.p[2], t.n[1], t.n[2]) * w[1] * w[2] +
                       mid(t.p[2], t.p[0], t.n[2], t.n[0]) * w[2] * w[0];
        EXPECT_LT((pn_quadratic_normal(t.p[0], t.p[1], t.p[2], t.n[0], t.n[1], t.n[2], w) -
                   n.normalized())
                      .norm(),
                  kExactTol);
    }
}

TEST(PnTriangle, JetMatchesFiniteDifferences) {
    std::mt19937 rng{3};
    for (int trial = 0; trial < kTrials; ++trial) {
        const PnPatch patch = random_triangle(rng).patch();
        const Vec3 w = random_barycentric(rng);
        const PatchJet jet = patch_jet(patch, w);
        EXPECT_LT((jet.position - patch_position(patch, w)).norm(), kExactTol);
        // f(u, v) -> (P, P_u, P_v), a 9-vector, differentiated in (u, v) = (w1, w2).
        const auto f = [&](const VecX& uv) {
            const PatchJet j = patch_jet(patch, Vec3(1 - uv[0] - uv[1], uv[0], uv[1]));
            VecX out(9);
            out << j.position, j.du, j.dv;
            return out;
        };
        const VecX uv = Vec2(w[1], w[2]);
        const MatX fd = test::central_difference_jacobian(f, uv, kFdStep);
        MatX exact(9, 2);
        exact << jet.du, jet.dv, jet.duu, jet.duv, jet.duv, jet.dvv;
        EXPECT_LT(test::relative_difference(exact, fd), kFdTol);
        // The true normal is perpendicular to both tangents.
        const Vec3 n = patch_normal(patch, w);
        EXPECT_LT(std::abs(n.dot(jet.du)) + std::abs(n.dot(jet.dv)), kExactTol);
    }
}

TEST(PnTriangle, PositionWeightsAreTheLinearMapWithNormalsFixed) {
    std::mt19937 rng{4};
    for (int trial = 0; trial < kTrials; ++trial) {
        const Triangle t = random_triangle(rng);
        const Vec3 w = random_barycentric(rng);
        const std::array<Mat3, 3> W = pn_position_weights(t.n[0], t.n[1], t.n[2], w);
        const Vec3 mapped = W[0] * t.p[0] + W[1] * t.p[1] + W[2] * t.p[2];
        EXPECT_LT((mapped - patch_position(t.patch(), w)).norm(), kExactTol);
        EXPECT_LT((W[0] + W[1] + W[2] - Mat3::Identity()).norm(), kExactTol);
        // d position / d (p0, p1, p2) by central differences, normals held fixed.
        const auto f = [&](const VecX& x) -> VecX {
            return patch_position(
                pn_patch(x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), t.n[0], t.n[1], t.n[2]),
                w);
        };
        VecX x(9);
        x << t.p[0], t.p[1], t.p[2];
        MatX exact(3, 9);
        exact << W[0], W[1], W[2];
        const MatX fd = test::central_difference_jacobian(f, x, kFdStep);
        EXPECT_LT(test::relative_difference(exact, fd), kLinearFdTol);
    }
}

TEST(PnTriangle, BulgeAndBoxBoundThePatch) {
    std::mt19937 rng{5};
    for (int trial = 0; trial < kTrials; ++trial) {
        const Triangle t = random_triangle(rng);
        const PnPatch patch = t.patch();
        const double bulge = patch_bulge(patch);
        const Aabb box = patch_bounding_box(patch);
        double deviation = 0.0;
        for (int i = 0; i < 200; ++i) {
            const Vec3 w = random_barycentric(rng);
            const Vec3 x = patch_position(patch, w);
            deviation = std::max(deviation, (x - flat_position(t, w)).norm());
            EXPECT_EQ(squared_distance(box, x), 0.0);
        }
        EXPECT_LE(deviation, bulge);
        EXPECT_GT(deviation, 0.2 * bulge);  // and the bound is not vacuous
    }
}

TEST(PnTriangle, ZeroAreaPatchOrNonUnitNormalIsAnError) {
    const Vec3 n = Vec3::UnitZ();
    EXPECT_THROW(pn_patch(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), n, n, n), Error);
    EXPECT_THROW(pn_patch(Vec3(1, 1, 1), Vec3(1, 1, 1), Vec3(1, 1, 1), n, n, n), Error);
    EXPECT_THROW(pn_patch(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), n, 2 * n, n), Error);
    EXPECT_THROW(pn_patch(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), n, Vec3::Zero(), n), Error);
}

}  // namespace
}  // namespace pn_triangle_test
}  // namespace bcid::geometry
