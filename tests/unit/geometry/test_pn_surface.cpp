#include <bcid/geometry/pn_surface.hpp>

#include <bcid/core/error.hpp>
#include <bcid/geometry/vertex_normals.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "support/brute_force_minimum.hpp"
#include "support/finite_difference.hpp"
#include "support/surface_meshes.hpp"

namespace bcid::geometry {
namespace pn_surface_test {
namespace {

constexpr double kRadius = 0.04;     // m, an organ-sized sphere
constexpr int kLevels = 2;           // 320 faces, edges ~ 0.3 radius
constexpr double kExactTol = 1e-12;  // m: identities up to rounding
constexpr double kMatchTol = 1e-6;   // of the edge length: BVH + Newton vs brute force
constexpr double kFdStep = 1e-7;     // m
constexpr double kFdTol = 1e-6;      // relative
constexpr double kPnGain = 10.0;     // the PN sphere is this many times closer than the flat
constexpr double kLipschitz = 2.0;   // projection steps <= this times the query steps
constexpr double kInsideLift = 0.9;  // queries at 0.9 R: inside, 1/3 edge deep
constexpr int kBruteDivisions = 12;  // samples per face edge before refinement
constexpr int kBruteFaces = 6;       // best faces refined

class PnSurfaceTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        s_sphere = test::icosphere(kLevels, kRadius);
        double total = 0.0;
        for (Index f = 0; f < s_sphere.faces.rows(); ++f)
            for (int a = 0; a < 3; ++a)
                total += (s_sphere.positions.row(s_sphere.faces(f, a)) -
                          s_sphere.positions.row(s_sphere.faces(f, (a + 1) % 3)))
                             .norm();
        s_edge = total / (3.0 * static_cast<double>(s_sphere.faces.rows()));
    }
    static PnSurface surface(SurfaceKind kind = SurfaceKind::Pn,
                             NormalField field = NormalField::Cubic) {
        PnSurfaceOptions options;
        options.kind = kind;
        options.normal_field = field;
        return PnSurface(s_sphere.positions, s_sphere.faces, options);
    }
    static inline mesh::SurfaceMesh s_sphere;
    static inline double s_edge = 0.0;  // mean edge length (m)
};

Vec3 random_direction(std::mt19937& rng) {
    std::normal_distribution<double> n(0.0, 1.0);
    return Vec3(n(rng), n(rng), n(rng)).normalized();
}

// The barycentric weights, in face g, of the point with weights w in face f (shared vertices).
Vec3 in_neighbour(const PnSurface& s, Index f, const Vec3& w, Index g) {
    Vec3 wg = Vec3::Zero();
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
            if (s.faces()(g, b) == s.faces()(f, a)) wg[b] = w[a];
    return wg;
}

// Reference closest point: every face sampled, the best faces refined by pattern search.
std::pair<Index, Vec3> brute_force_closest(const PnSurface& s, const Vec3& q) {
    std::vector<std::pair<double, Index>> ranked;
    std::vector<test::BarycentricMinimum> sampled;
    for (Index f = 0; f < s.num_faces(); ++f) {
        const auto d = [&](const Vec3& w) { return (s.position(f, w) - q).squaredNorm(); };
        sampled.push_back(test::sampled_minimum(d, kBruteDivisions));
        ranked.emplace_back(sampled.back().value, f);
    }
    std::sort(ranked.begin(), ranked.end());
    double best = std::numeric_limits<double>::infinity();
    std::pair<Index, Vec3> out{-1, Vec3::Zero()};
    for (int k = 0; k < kBruteFaces; ++k) {
        const Index f = ranked[static_cast<size_t>(k)].second;
        const auto d = [&](const Vec3& w) { return (s.position(f, w) - q).squaredNorm(); };
        const test::BarycentricMinimum m =
            test::refined_minimum(d, sampled[static_cast<size_t>(f)], 1.0 / kBruteDivisions);
        if (m.value < best) {
            best = m.value;
            out = {f, s.position(f, m.w)};
        }
    }
    return out;
}

TEST_F(PnSurfaceTest, PatchesInterpolateVerticesAndNormalsAndMeetAlongEdges) {
    for (const NormalField field : {NormalField::Cubic, NormalField::PnQuadratic}) {
        const PnSurface s = surface(SurfaceKind::Pn, field);
        double gap = 0.0, normal_gap = 0.0;
        for (Index f = 0; f < s.num_faces(); ++f) {
            for (int a = 0; a < 3; ++a) {
                const int v = s.faces()(f, a);
                EXPECT_LT((s.position(f, Vec3::Unit(a)) - s.positions().row(v).transpose()).norm(),
                          kExactTol);
                EXPECT_LT(
                    (s.normal(f, Vec3::Unit(a)) - s.vertex_normals().row(v).transpose()).norm(),
                    kExactTol);
            }
            for (int k = 0; k < 3; ++k) {
                const Index g = s.neighbour(f, k);
                ASSERT_GE(g, 0);  // the sphere is closed
                for (int i = 0; i <= 20; ++i) {
                    Vec3 w = Vec3::Zero();
                    w[(k + 1) % 3] = i / 20.0;
                    w[(k + 2) % 3] = 1.0 - i / 20.0;
                    const Vec3 wg = in_neighbour(s, f, w, g);
                    gap = std::max(gap, (s.position(f, w) - s.position(g, wg)).norm());
                    normal_gap = std::max(normal_gap, (s.normal(f, w) - s.normal(g, wg)).norm());
                }
            }
        }
        EXPECT_LT(gap, kExactTol);  // C0
        // The quadratic normal field is continuous too; the cubic patch's true normal is not.
        if (field == NormalField::PnQuadratic) {
            EXPECT_LT(normal_gap, kExactTol);
        } else {
            EXPECT_GT(normal_gap, 1e-3);
        }
    }
}

TEST_F(PnSurfaceTest, PnSurfaceIsMuchCloserToTheSphereThanTheFlatMesh) {
    const PnSurface pn = surface(SurfaceKind::Pn), flat = surface(SurfaceKind::Flat);
    double pn_error = 0.0, flat_error = 0.0;
    constexpr int n = 16;
    for (Index f = 0; f < pn.num_faces(); ++f)
        for (int i = 0; i <= n; ++i)
            for (int j = 0; i + j <= n; ++j) {
                const Vec3 w(double(n - i - j) / n, double(i) / n, double(j) / n);
                pn_error = std::max(pn_error, std::abs(pn.position(f, w).norm() - kRadius));
                flat_error = std::max(flat_error, std::abs(flat.position(f, w).norm() - kRadius));
            }
    std::printf(
        "[          ] max distance to the sphere (radius %.3g m, %lld faces, edge %.3g m):"
        " flat %.3e m, PN %.3e m (%.1fx closer)\n",
        kRadius, static_cast<long long>(pn.num_faces()), s_edge, flat_error, pn_error,
        flat_error / pn_error);
    EXPECT_LT(kPnGain * pn_error, flat_error);
}

TEST_F(PnSurfaceTest, ClosestPointMatchesBruteForceInsideOutsideAndNearFeatures) {
    std::mt19937 rng{0};
    std::vector<Vec3> queries;
    for (const double r : {0.5, 0.8, 0.95, 0.99, 1.0, 1.01, 1.05, 1.3, 2.0})
        for (int i = 0; i < 6; ++i) queries.push_back(r * kRadius * random_direction(rng));
    // Near vertices and edge points, on the (edge- or vertex-) normal through them, both sides.
    std::uniform_real_distribution<double> off(-1e-3, 1e-3), along(0.0, 1.0);
    const PnSurface pn = surface();
    for (int i = 0; i < 12; ++i) {
        const Index f = static_cast<Index>(rng() % static_cast<unsigned>(s_sphere.faces.rows()));
        const Index g = pn.neighbour(f, 2);
        const double t = along(rng);
        const Vec3 w(1 - t, t, 0);
        const Vec3 edge_point = pn.position(f, w);
        const Vec3 edge_normal =
            (pn.normal(f, w) + pn.normal(g, in_neighbour(pn, f, w, g))).normalized();
        const Vec3 vertex = pn.positions().row(pn.faces()(f, 0));
        const Vec3 vertex_normal = pn.vertex_normals().row(pn.faces()(f, 0));
        for (const double h : {-0.02, 0.0, 0.02}) {
            const Vec3 jitter = 1e-3 * std::abs(h) * s_edge * Vec3(off(rng), off(rng), off(rng));
            queries.push_back(edge_point + h * s_edge * edge_normal + jitter);
            queries.push_back(vertex + h * s_edge * vertex_normal + jitter);
        }
    }
    for (const SurfaceKind kind : {SurfaceKind::Pn, SurfaceKind::Flat}) {
        const PnSurface s = surface(kind);
        int edges = 0, vertices = 0;
        for (const Vec3& q : queries) {
            const ClosestPoint c = s.closest_point(q);
            const auto [face, point] = brute_force_closest(s, q);
            EXPECT_LE(std::abs(c.signed_distance), (point - q).norm() + kExactTol);
            EXPECT_LT((c.point - point).norm(), kMatchTol * s_edge)
                << "query " << q.transpose() << " face " << c.face << " vs " << face;
            EXPECT_LT((s.position(c.face, c.barycentric) - c.point).norm(), kExactTol);
            EXPECT_NEAR(c.barycentric.sum(), 1.0, kExactTol);
            EXPECT_NEAR(c.normal.norm(), 1.0, kExactTol);
            EXPECT_NEAR(std::abs(c.signed_distance), (q - c.point).norm(), kExactTol);
            edges += c.feature == Feature::Edge;
            vertices += c.feature == Feature::Vertex;
        }
        EXPECT_GT(edges, 0);
        if (kind == SurfaceKind::Flat) {
            EXPECT_GT(vertices, 0);
        }
    }
}

TEST(PnSurface, ClosestDistanceMatchesBruteForceOnCoarseAndSaddleSurfaces) {
    // Coarse spheres bulge far from their triangles (the tree's boxes and bounds must hold
    // the patches); the torus adds saddles and concave regions. Queries within half a tube
    // radius of the torus, and 0.5 to 2 radii from the spheres' centre.
    std::mt19937 rng{6};
    struct Case {
        mesh::SurfaceMesh mesh;
        double radius;
        bool torus;
    };
    const Case cases[] = {{test::icosphere(0, kRadius), kRadius, false},
                          {test::icosphere(1, kRadius), kRadius, false},
                          {test::torus(12, 6, 0.05, 0.02), 0.02, true}};
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (const Case& c : cases) {
        for (const SurfaceKind kind : {SurfaceKind::Pn, SurfaceKind::Flat}) {
            PnSurfaceOptions options;
            options.kind = kind;
            const PnSurface s(c.mesh.positions, c.mesh.faces, options);
            const double edge = (c.mesh.positions.row(c.mesh.faces(0, 0)) -
                                 c.mesh.positions.row(c.mesh.faces(0, 1)))
                                    .norm();
            for (int i = 0; i < 40; ++i) {
                Vec3 q;
                if (c.torus) {
                    const double a = 2 * std::numbers::pi * u(rng),
                                 b = 2 * std::numbers::pi * u(rng);
                    const double r = c.radius * (0.5 + u(rng));
                    q << (0.05 + r * std::cos(b)) * std::cos(a),
                        (0.05 + r * std::cos(b)) * std::sin(a), r * std::sin(b);
                } else {
                    q = c.radius * (0.5 + 1.5 * u(rng)) * random_direction(rng);
                }
                const ClosestPoint cp = s.closest_point(q);
                const double reference = (brute_force_closest(s, q).second - q).norm();
                EXPECT_NEAR(std::abs(cp.signed_distance), reference, kMatchTol * edge)
                    << "query " << q.transpose() << (c.torus ? " torus" : " sphere");
            }
        }
    }
}

TEST_F(PnSurfaceTest, EdgeAndVertexNormalsArePseudoNormals) {
    for (const SurfaceKind kind : {SurfaceKind::Pn, SurfaceKind::Flat}) {
        const PnSurface s = surface(kind);
        int edges = 0, vertices = 0;
        for (Index f = 0; f < s.num_faces(); f += 17) {
            const Vec3 w(0.3, 0.7, 0.0);  // on edge 2 (w2 = 0), shared with neighbour g
            const Index g = s.neighbour(f, 2);
            const Vec3 pseudo =
                (s.normal(f, w) + s.normal(g, in_neighbour(s, f, w, g))).normalized();
            const ClosestPoint e = s.closest_point(s.position(f, w) + 0.01 * s_edge * pseudo);
            if (e.feature == Feature::Edge) {
                ++edges;
                EXPECT_LT((e.normal - pseudo).norm(), 1e-9);
            }
            const int v = s.faces()(f, 0);
            const Vec3 n = s.vertex_normals().row(v);
            const ClosestPoint c = s.closest_point(Vec3(s.positions().row(v)) + 0.01 * s_edge * n);
            if (c.feature == Feature::Vertex) {
                ++vertices;
                EXPECT_EQ(c.normal, n);
            }
        }
        EXPECT_GT(edges, 5);
        if (kind == SurfaceKind::Flat) {
            EXPECT_GT(vertices, 5);
        }
    }
}

TEST_F(PnSurfaceTest, SignedDistanceAndNormalPointOutward) {
    std::mt19937 rng{1};
    for (const SurfaceKind kind : {SurfaceKind::Pn, SurfaceKind::Flat}) {
        const PnSurface s = surface(kind);
        for (int i = 0; i < 200; ++i) {
            const Vec3 d = random_direction(rng);
            for (const double r : {0.7, 0.97, 1.03, 1.5}) {
                const ClosestPoint c = s.closest_point(r * kRadius * d);
                EXPECT_EQ(c.signed_distance > 0, r > 1) << r << " " << d.transpose();
                EXPECT_GT(c.normal.dot(c.point.normalized()), 0.95);
            }
        }
    }
}

TEST_F(PnSurfaceTest, MappingRowReproducesTheClosestPoint) {
    std::mt19937 rng{2};
    for (const SurfaceKind kind : {SurfaceKind::Pn, SurfaceKind::Flat}) {
        const PnSurface s = surface(kind);
        for (int i = 0; i < 200; ++i) {
            const ClosestPoint c =
                s.closest_point(kRadius * (0.9 + 0.2 * (i % 3) / 2.0) * random_direction(rng));
            const MappingRow row = s.mapping_row(c);
            EXPECT_LT((row.apply(s.positions()) - c.point).norm(), kExactTol);
            for (int a = 0; a < 3; ++a) {
                EXPECT_EQ(row.vertices[static_cast<size_t>(a)], s.faces()(c.face, a));
                if (kind == SurfaceKind::Flat) {
                    const Mat3 expected = c.barycentric[a] * Mat3::Identity();
                    EXPECT_EQ(Mat3(row.weights.block<3, 3>(0, 3 * a)), expected);
                }
            }
        }
    }
    EXPECT_THROW((void)surface().mapping_row(ClosestPoint{}), Error);
}

TEST_F(PnSurfaceTest, MappingRowMatchesFiniteDifferencesWithNormalsFixed) {
    std::mt19937 rng{3};
    const PnSurface s = surface();
    double neglected = 0.0;
    for (int i = 0; i < 20; ++i) {
        const ClosestPoint c = s.closest_point(1.02 * kRadius * random_direction(rng));
        const MappingRow row = s.mapping_row(c);
        const Vec3 n[3] = {s.vertex_normals().row(row.vertices[0]),
                           s.vertex_normals().row(row.vertices[1]),
                           s.vertex_normals().row(row.vertices[2])};
        VecX x(9);
        for (int a = 0; a < 3; ++a)
            x.segment<3>(3 * a) = s.positions().row(row.vertices[static_cast<size_t>(a)]);
        const auto fixed_normals = [&](const VecX& y) -> VecX {
            return patch_position(
                pn_patch(y.segment<3>(0), y.segment<3>(3), y.segment<3>(6), n[0], n[1], n[2]),
                c.barycentric);
        };
        const MatX J = row.weights;
        EXPECT_LT(test::relative_difference(
                      J, test::central_difference_jacobian(fixed_normals, x, kFdStep)),
                  kFdTol);
        // The part left out: the normals follow the nodes too. Its normal component is what
        // the binding's constraint would see.
        const auto moving_normals = [&](const VecX& y) -> VecX {
            MatX3 p = s.positions();
            for (int a = 0; a < 3; ++a)
                p.row(row.vertices[static_cast<size_t>(a)]) = y.segment<3>(3 * a);
            return PnSurface(p, s.faces()).position(c.face, c.barycentric);
        };
        const MatX full = test::central_difference_jacobian(moving_normals, x, kFdStep);
        neglected = std::max(neglected, (c.normal.transpose() * (full - J)).norm() /
                                            (c.normal.transpose() * J).norm());
    }
    std::printf("[          ] normal part of the neglected normal derivative: %.3g of n^T J\n",
                neglected);
}

// Walks q along a straight path from face 7's centroid through `through` (an edge midpoint or a
// vertex) to as far beyond, at `lift` times the radius; returns the largest projection step
// (m) and the largest ratio of projection step to query step, and checks that the path
// crosses faces and that the signed distance is 1-Lipschitz.
std::pair<double, double> walk(const PnSurface& s, bool through_vertex, double lift) {
    constexpr int steps = 2000;
    const Index f = 7;
    const Vec3 p0 = s.positions().row(s.faces()(f, 0)), p1 = s.positions().row(s.faces()(f, 1)),
               p2 = s.positions().row(s.faces()(f, 2));
    const Vec3 centroid = (p0 + p1 + p2) / 3;
    const Vec3 through = through_vertex ? p2 : Vec3(0.5 * (p0 + p1));
    const auto query = [&](int i) {
        return Vec3(lift * kRadius *
                    (centroid + (2.0 * i / steps) * (through - centroid)).normalized());
    };
    ClosestPoint previous = s.closest_point(query(0));
    int crossings = 0;
    double worst_jump = 0.0, worst_ratio = 0.0;
    for (int i = 1; i <= steps; ++i) {
        const ClosestPoint c = s.closest_point(query(i));
        const double step = (query(i) - query(i - 1)).norm();
        const double jump = (c.point - previous.point).norm();
        worst_jump = std::max(worst_jump, jump);
        worst_ratio = std::max(worst_ratio, jump / step);
        EXPECT_LE(std::abs(c.signed_distance - previous.signed_distance), step * (1 + 1e-9));
        crossings += c.face != previous.face;
        previous = c;
    }
    EXPECT_GT(crossings, 0);  // the path did leave the face
    return {worst_jump, worst_ratio};
}

TEST_F(PnSurfaceTest, ProjectionIsContinuousAcrossEdgesAndVertices) {
    const PnSurface pn = surface(), flat = surface(SurfaceKind::Flat);
    for (const bool through_vertex : {false, true}) {
        // On and outside the surface, the convex side of every crease: no jump at all.
        for (const double lift : {1.0, 1.02, 1.1}) {
            EXPECT_LT(walk(pn, through_vertex, lift).second, kLipschitz)
                << "lift " << lift << (through_vertex ? " through a vertex" : " through an edge");
        }
        // Inside, below a convex crease, the closest point of any surface that is C0 but not
        // G1 jumps by about depth x crease angle; the PN surface's creases are shallow.
        const double pn_jump = walk(pn, through_vertex, kInsideLift).first;
        const double flat_jump = walk(flat, through_vertex, kInsideLift).first;
        std::printf(
            "[          ] largest projection step at depth %.2g R %s: flat %.2e m, PN %.2e m\n",
            1 - kInsideLift, through_vertex ? "through a vertex" : "through an edge", flat_jump,
            pn_jump);
        EXPECT_LT(kPnGain * pn_jump, flat_jump);
    }
}

TEST_F(PnSurfaceTest, UpdateFollowsMovedNodesLikeARebuild) {
    std::mt19937 rng{4};
    PnSurface s = surface();
    MatX3 moved = s.positions();
    std::uniform_real_distribution<double> u(-0.05, 0.05);
    const Mat3 R = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    for (Index v = 0; v < moved.rows(); ++v) {
        const Vec3 p = moved.row(v);
        moved.row(v) = (R * Vec3(1.3 * p[0], p[1], 0.8 * p[2]) + Vec3(0.01, 0, 0) +
                        s_edge * Vec3(u(rng), u(rng), u(rng)))
                           .transpose();
    }
    s.update(moved);
    const PnSurface rebuilt(moved, s_sphere.faces);
    EXPECT_EQ(s.vertex_normals(), rebuilt.vertex_normals());
    for (int i = 0; i < 300; ++i) {
        const Vec3 q = Vec3(0.01, 0, 0) + kRadius * (0.5 + i / 200.0) * random_direction(rng);
        const ClosestPoint a = s.closest_point(q), b = rebuilt.closest_point(q);
        EXPECT_LT((a.point - b.point).norm(), kExactTol);
        EXPECT_NEAR(a.signed_distance, b.signed_distance, kExactTol);
    }
}

TEST_F(PnSurfaceTest, BatchQueryEqualsSingleQueries) {
    std::mt19937 rng{5};
    const PnSurface s = surface();
    MatX3 queries(2000, 3);
    for (Index i = 0; i < queries.rows(); ++i)
        queries.row(i) = kRadius * (0.5 + 1.5 * i / 2000.0) * random_direction(rng);
    const std::vector<ClosestPoint> batch = s.closest_points(queries);
    ASSERT_EQ(batch.size(), 2000u);
    for (Index i = 0; i < queries.rows(); ++i) {
        const ClosestPoint c = s.closest_point(queries.row(i));
        const ClosestPoint& b = batch[static_cast<size_t>(i)];
        EXPECT_EQ(b.face, c.face);
        EXPECT_EQ(b.barycentric, c.barycentric);  // bitwise: no dependence on the threads
        EXPECT_EQ(b.signed_distance, c.signed_distance);
    }
}

TEST_F(PnSurfaceTest, DefaultsAndNormalFieldSelection) {
    const PnSurface s(s_sphere.positions, s_sphere.faces);
    EXPECT_EQ(s.options().kind, SurfaceKind::Pn);
    EXPECT_EQ(s.options().normal_field, NormalField::Cubic);
    const PnSurface quadratic = surface(SurfaceKind::Pn, NormalField::PnQuadratic);
    const Vec3 w(0.2, 0.3, 0.5);
    const auto& f = s.faces();
    const auto& n = s.vertex_normals();
    const auto& p = s.positions();
    EXPECT_LT((quadratic.normal(3, w) - pn_quadratic_normal(p.row(f(3, 0)), p.row(f(3, 1)),
                                                            p.row(f(3, 2)), n.row(f(3, 0)),
                                                            n.row(f(3, 1)), n.row(f(3, 2)), w))
                  .norm(),
              kExactTol);
    const PatchJet jet = patch_jet(pn_patch(p.row(f(3, 0)), p.row(f(3, 1)), p.row(f(3, 2)),
                                            n.row(f(3, 0)), n.row(f(3, 1)), n.row(f(3, 2))),
                                   w);
    EXPECT_LT(std::abs(s.normal(3, w).dot(jet.du)) + std::abs(s.normal(3, w).dot(jet.dv)),
              kExactTol);
}

TEST_F(PnSurfaceTest, FacesMayIndexALargerNodeArray) {
    // As for an FE mesh: the boundary faces index the volume nodes, interior nodes unused.
    MatX3 positions(s_sphere.positions.rows() + 5, 3);
    positions << MatX3::Zero(5, 3), s_sphere.positions;
    MatX3i faces = s_sphere.faces.array() + 5;
    const PnSurface s(positions, faces);
    const PnSurface compact = surface();
    const Vec3 q(0.01, 0.03, -0.02);
    EXPECT_LT((s.closest_point(q).point - compact.closest_point(q).point).norm(), kExactTol);
    EXPECT_GE(s.mapping_row(s.closest_point(q)).vertices[0], 5);
    EXPECT_EQ(s.vertex_normals().row(0).norm(), 0.0);
}

TEST(PnSurface, OpenSurfaceHasNoNeighbourOnItsBoundary) {
    MatX3 positions(4, 3);
    positions << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
    MatX3i faces(2, 3);
    faces << 0, 1, 2, 0, 2, 3;
    const PnSurface s(positions, faces);
    EXPECT_EQ(s.neighbour(0, 1), 1);  // the diagonal (0, 2) is opposite local vertex 1
    EXPECT_EQ(s.neighbour(0, 0), -1);
    const ClosestPoint c = s.closest_point(Vec3(2, 0.5, 1));
    EXPECT_EQ(c.feature, Feature::Edge);
    EXPECT_LT((c.point - Vec3(1, 0.5, 0)).norm(), kExactTol);  // planar: the PN patch is flat
    EXPECT_GT(c.signed_distance, 0.0);
    const ClosestPoint below = s.closest_point(Vec3(0.3, 0.6, -0.5));
    EXPECT_NEAR(below.signed_distance, -0.5, kExactTol);
}

// The message of the bcid::Error thrown by f, or "" if none.
template <typename F>
std::string error_of(F&& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST_F(PnSurfaceTest, DegenerateInputIsAClearErrorNotNaN) {
    const MatX3& p = s_sphere.positions;
    const MatX3i& f = s_sphere.faces;
    {
        MatX3 collapsed = p;  // face 10 shrinks to a point: a zero-area patch
        collapsed.row(f(10, 1)) = collapsed.row(f(10, 0));
        collapsed.row(f(10, 2)) = collapsed.row(f(10, 0));
        const std::string m = error_of([&] { PnSurface(collapsed, f); });
        EXPECT_NE(m.find("zero area"), std::string::npos) << m;
    }
    {
        MatX3 flat = p;  // vertex 2 of face 11 onto its opposite edge: a sliver of zero area
        flat.row(f(11, 2)) = 0.5 * (p.row(f(11, 0)) + p.row(f(11, 1)));
        const std::string m = error_of([&] { PnSurface(flat, f); });
        EXPECT_NE(m.find("zero area"), std::string::npos) << m;
    }
    {
        MatX3i repeated = f;
        repeated(4, 2) = repeated(4, 0);
        EXPECT_NE(error_of([&] { PnSurface(p, repeated); }).find("triangle 4"), std::string::npos);
    }
    {
        MatX3 nan = p;
        nan(f(5, 1), 2) = std::numeric_limits<double>::quiet_NaN();
        EXPECT_NE(error_of([&] { PnSurface(nan, f); }).find("non-finite"), std::string::npos);
    }
    PnSurface s = surface();
    MatX3 collapsed = p;
    collapsed.row(f(12, 1)) = collapsed.row(f(12, 0));
    EXPECT_NE(error_of([&] { s.update(collapsed); }).find("triangle"), std::string::npos);
    EXPECT_THROW(s.update(MatX3(3, 3)), Error);
    // A failed update leaves the surface as it was.
    EXPECT_EQ(s.positions(), p);
    EXPECT_TRUE(s.closest_point(Vec3(0.01, 0.02, 0.03)).point.allFinite());
    EXPECT_THROW((void)s.closest_point(Vec3(0, std::numeric_limits<double>::quiet_NaN(), 0)),
                 Error);
    MatX3 queries = MatX3::Zero(3, 3);
    queries(1, 0) = std::numeric_limits<double>::infinity();
    EXPECT_NE(error_of([&] { (void)s.closest_points(queries); }).find("query 1"),
              std::string::npos);
}

}  // namespace
}  // namespace pn_surface_test
}  // namespace bcid::geometry
