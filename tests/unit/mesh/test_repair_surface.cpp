// Tests of repair_surface: flips, duplicates, soups, holes, fins, degenerate and unused input.
#include <bcid/mesh/repair_surface.hpp>

#include <bcid/core/error.hpp>
#include <support/surface_meshes.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>
#include <random>
#include <set>
#include <utility>
#include <vector>

namespace bcid::mesh {
namespace {

constexpr double kVolumeRelative = 1e-12;  // relative, same triangles in another order

SurfaceMesh sphere() {
    return test::icosphere(3, 0.05);
}  // 1280 triangles, radius 5 cm

void reverse(SurfaceMesh& s, Index f) {
    std::swap(s.faces(f, 1), s.faces(f, 2));
}

// `count` distinct face indices out of `num_faces`, seeded.
std::vector<Index> pick(Index num_faces, Index count, std::mt19937& rng) {
    std::vector<Index> all(static_cast<size_t>(num_faces));
    std::iota(all.begin(), all.end(), Index{0});
    std::shuffle(all.begin(), all.end(), rng);
    all.resize(static_cast<size_t>(count));
    return all;
}

// Number of directed edges used by two triangles: 0 for a consistently oriented surface.
Index repeated_directed_edges(const SurfaceMesh& s) {
    std::map<std::pair<int, int>, int> uses;
    Index repeated = 0;
    for (Index f = 0; f < s.num_faces(); ++f)
        for (int a = 0; a < 3; ++a)
            if (++uses[{s.faces(f, a), s.faces(f, (a + 1) % 3)}] == 2) ++repeated;
    return repeated;
}

// Triangles of a sphere about the origin whose normal points inward.
Index inward_faces(const SurfaceMesh& s) {
    Index inward = 0;
    for (Index f = 0; f < s.num_faces(); ++f) {
        const Vec3 p0 = s.positions.row(s.faces(f, 0)), p1 = s.positions.row(s.faces(f, 1)),
                   p2 = s.positions.row(s.faces(f, 2));
        if ((p1 - p0).cross(p2 - p0).dot(p0 + p1 + p2) < 0.0) ++inward;
    }
    return inward;
}

TEST(RepairSurface, LeavesACleanClosedSurfaceAsItIs) {
    const SurfaceMesh s = sphere();
    const SurfaceRepair r = repair_surface(s);
    EXPECT_EQ(r.surface.positions, s.positions);
    EXPECT_EQ(r.surface.faces, s.faces);
    EXPECT_EQ(r.report.flipped_triangles + r.report.merged_vertices + r.report.duplicate_triangles +
                  r.report.degenerate_triangles + r.report.unused_vertices,
              0);
    EXPECT_TRUE(r.report.closed);
    EXPECT_EQ(r.report.components, 1);
    EXPECT_EQ(r.report.boundary_edges, 0);
    ASSERT_EQ(r.components.size(), 1u);
    EXPECT_NEAR(r.components[0].volume, enclosed_volume(s), kVolumeRelative * enclosed_volume(s));
    EXPECT_EQ(describe(r.report), "");
    for (Index i = 0; i < s.num_vertices(); ++i) EXPECT_EQ(r.vertex_map[i], i);
}

TEST(RepairSurface, FlipsOnePercentOfTrianglesBackOutward) {
    const SurfaceMesh truth = sphere();
    SurfaceMesh s = truth;
    std::mt19937 rng{0};
    const Index count = truth.num_faces() / 100;
    for (const Index f : pick(s.num_faces(), count, rng)) reverse(s, f);
    const SurfaceRepair r = repair_surface(s);
    EXPECT_EQ(r.report.flipped_triangles, count);
    EXPECT_EQ(r.surface.faces, truth.faces);
    EXPECT_NO_THROW(check_closed_manifold(r.surface, "sphere"));
    EXPECT_GT(enclosed_volume(r.surface), 0.0);
    EXPECT_NE(describe(r.report).find(fmt::format("flipped {} triangles", count)),
              std::string::npos);
}

TEST(RepairSurface, TurnsAnInsideOutClosedSurfaceOutward) {
    SurfaceMesh s = test::capped_cylinder(24, 6, 0.02, 0.05);  // sharp rims, flat caps
    for (Index f = 0; f < s.num_faces(); ++f) reverse(s, f);
    ASSERT_LT(enclosed_volume(s), 0.0);
    const SurfaceRepair r = repair_surface(s);
    EXPECT_EQ(r.report.flipped_triangles, s.num_faces());
    EXPECT_TRUE(r.report.closed);
    EXPECT_GT(enclosed_volume(r.surface), 0.0);
    EXPECT_NO_THROW(check_closed_manifold(r.surface, "cylinder"));
}

TEST(RepairSurface, RemovesDuplicatedTrianglesInAnyOrder) {
    const SurfaceMesh truth = sphere();
    SurfaceMesh s = truth;
    std::mt19937 rng{0};
    const std::vector<Index> copies = pick(truth.num_faces(), 12, rng);
    s.faces.conservativeResize(truth.num_faces() + 12, 3);
    for (size_t k = 0; k < copies.size(); ++k) {
        const Index row = truth.num_faces() + static_cast<Index>(k);
        const int shift = static_cast<int>(k % 3);
        for (int a = 0; a < 3; ++a) s.faces(row, a) = truth.faces(copies[k], (a + shift) % 3);
        if (k % 2 == 1) reverse(s, row);  // the same vertex set, the other orientation
    }
    const SurfaceRepair r = repair_surface(s);
    EXPECT_EQ(r.report.duplicate_triangles, 12);
    EXPECT_EQ(r.surface.faces, truth.faces);
    EXPECT_TRUE(r.report.closed);
    EXPECT_EQ(r.report.non_manifold_edges, 0);
}

TEST(RepairSurface, MergesASoupIntoTheClosedSurface) {
    const SurfaceMesh truth = sphere();
    SurfaceMesh soup;
    soup.positions.resize(3 * truth.num_faces(), 3);
    soup.faces.resize(truth.num_faces(), 3);
    std::mt19937 rng{0};
    std::uniform_real_distribution<double> noise(-1e-12, 1e-12);  // m, far below 1e-9 of 0.1 m
    for (Index f = 0; f < truth.num_faces(); ++f)
        for (int a = 0; a < 3; ++a) {
            const Index v = 3 * f + a;
            for (int k = 0; k < 3; ++k)
                soup.positions(v, k) = truth.positions(truth.faces(f, a), k) + noise(rng);
            soup.faces(f, a) = static_cast<int>(v);
        }
    const SurfaceRepair r = repair_surface(soup);
    EXPECT_EQ(r.surface.num_vertices(), truth.num_vertices());
    EXPECT_EQ(r.report.merged_vertices, soup.num_vertices() - truth.num_vertices());
    EXPECT_EQ(r.surface.num_faces(), truth.num_faces());
    EXPECT_TRUE(r.report.closed);
    EXPECT_NO_THROW(check_closed_manifold(r.surface, "soup"));
    EXPECT_NEAR(enclosed_volume(r.surface), enclosed_volume(truth), 1e-9 * enclosed_volume(truth));
    for (Index v = 0; v < soup.num_vertices(); ++v) EXPECT_GE(r.vertex_map[v], 0);
}

TEST(RepairSurface, ReportsHolesAndStillOrientsConsistently) {
    const SurfaceMesh truth = sphere();
    // Remove triangles that share no vertex with one another: each leaves a 3-edge hole.
    std::mt19937 rng{0};
    std::set<int> touched;
    std::vector<char> removed(static_cast<size_t>(truth.num_faces()), 0);
    Index holes = 0;
    for (const Index f : pick(truth.num_faces(), truth.num_faces(), rng)) {
        if (holes == 20) break;
        const auto row = truth.faces.row(f);
        if (touched.count(row[0]) || touched.count(row[1]) || touched.count(row[2])) continue;
        touched.insert({row[0], row[1], row[2]});
        removed[static_cast<size_t>(f)] = 1;
        ++holes;
    }
    SurfaceMesh s;
    s.positions = truth.positions;
    for (Index f = 0; f < truth.num_faces(); ++f)
        if (!removed[static_cast<size_t>(f)]) {
            s.faces.conservativeResize(s.num_faces() + 1, 3);
            s.faces.row(s.num_faces() - 1) = truth.faces.row(f);
        }
    const SurfaceMesh open = s;
    for (const Index f : pick(s.num_faces(), s.num_faces() / 100, rng)) reverse(s, f);
    const SurfaceRepair r = repair_surface(s);
    EXPECT_FALSE(r.report.closed);
    EXPECT_EQ(r.report.boundary_edges, 3 * holes);
    EXPECT_EQ(r.report.components, 1);
    EXPECT_EQ(r.report.closed_components, 0);
    EXPECT_EQ(r.report.flipped_triangles, s.num_faces() / 100);
    EXPECT_EQ(r.surface.faces, open.faces);  // the majority's (outward) orientation
    EXPECT_EQ(repeated_directed_edges(r.surface), 0);
    EXPECT_NE(describe(r.report).find(fmt::format("{} boundary edges", 3 * holes)),
              std::string::npos);
}

TEST(RepairSurface, AnOpenSurfaceKeepsTheOrientationOfMostOfItsTriangles) {
    // The upper half of the sphere, inside out except for 10 % of its triangles.
    const SurfaceMesh truth = sphere();
    SurfaceMesh s;
    s.positions = truth.positions;
    for (Index f = 0; f < truth.num_faces(); ++f)
        if (truth.positions(truth.faces(f, 0), 2) + truth.positions(truth.faces(f, 1), 2) +
                truth.positions(truth.faces(f, 2), 2) >
            0.0) {
            s.faces.conservativeResize(s.num_faces() + 1, 3);
            s.faces.row(s.num_faces() - 1) = truth.faces.row(f);
        }
    for (Index f = 0; f < s.num_faces(); ++f) reverse(s, f);
    std::mt19937 rng{0};
    for (const Index f : pick(s.num_faces(), s.num_faces() / 10, rng)) reverse(s, f);
    const SurfaceRepair r = repair_surface(s);
    EXPECT_EQ(r.report.components, 1);
    EXPECT_FALSE(r.report.closed);
    EXPECT_EQ(r.report.flipped_triangles, s.num_faces() / 10);
    EXPECT_EQ(inward_faces(r.surface), r.surface.num_faces());
    EXPECT_EQ(r.report.unused_vertices, truth.num_vertices() - r.surface.num_vertices());
}

TEST(RepairSurface, CountsAndKeepsAFinOnAnEdge) {
    const SurfaceMesh truth = sphere();
    SurfaceMesh s = truth;
    const int a = truth.faces(0, 0), b = truth.faces(0, 1);
    const Vec3 tip = 0.5 * (truth.positions.row(a) + truth.positions.row(b)).transpose() * 1.1;
    s.positions.conservativeResize(truth.num_vertices() + 1, 3);
    s.positions.row(truth.num_vertices()) = tip;
    s.faces.conservativeResize(truth.num_faces() + 1, 3);
    s.faces.row(truth.num_faces()) << a, b, static_cast<int>(truth.num_vertices());
    reverse(s, 5);
    const SurfaceRepair r = repair_surface(s);
    EXPECT_EQ(r.report.non_manifold_edges, 1);
    EXPECT_EQ(r.report.boundary_edges, 2);
    EXPECT_EQ(r.report.components, 2);
    EXPECT_EQ(r.report.closed_components, 1);
    EXPECT_FALSE(r.report.closed);
    EXPECT_EQ(r.surface.num_faces(), s.num_faces());
    EXPECT_EQ(r.surface.faces.topRows(truth.num_faces()), truth.faces);
    ASSERT_EQ(r.components.size(), 2u);
    EXPECT_TRUE(r.components[0].closed);
    EXPECT_FALSE(r.components[1].closed);
    EXPECT_EQ(r.face_component[truth.num_faces()], 1);
    EXPECT_NE(describe(r.report).find("kept 1 non-manifold edges"), std::string::npos);
}

TEST(RepairSurface, RemovesDegenerateTrianglesAndDropsUnusedVertices) {
    const SurfaceMesh truth = sphere();
    SurfaceMesh s;
    // Two unused vertices first: every index moves by two.
    s.positions.resize(truth.num_vertices() + 3, 3);
    s.positions.row(0) << 1, 2, 3;
    s.positions.row(1) << 4, 5, 6;
    s.positions.middleRows(2, truth.num_vertices()) = truth.positions;
    const int a = truth.faces(0, 0) + 2, b = truth.faces(0, 1) + 2;
    s.positions.row(truth.num_vertices() + 2) =
        0.5 * (s.positions.row(a) + s.positions.row(b));  // on the edge ab: zero area
    s.faces = truth.faces.array() + 2;
    s.faces.conservativeResize(truth.num_faces() + 2, 3);
    s.faces.row(truth.num_faces()) << a, a, b;
    s.faces.row(truth.num_faces() + 1) << a, b, static_cast<int>(truth.num_vertices() + 2);
    const SurfaceRepair r = repair_surface(s);
    EXPECT_EQ(r.report.degenerate_triangles, 2);
    EXPECT_EQ(r.report.unused_vertices, 3);
    EXPECT_EQ(r.surface.positions, truth.positions);
    EXPECT_EQ(r.surface.faces, truth.faces);
    EXPECT_EQ(r.vertex_map[0], -1);
    EXPECT_EQ(r.vertex_map[2], 0);
    EXPECT_EQ(r.source_face[0], 0);
    EXPECT_TRUE(r.report.closed);
}

TEST(RepairSurface, OrientsEachClosedComponentOutward) {
    const SurfaceMesh one = sphere();
    SurfaceMesh s;
    s.positions.resize(2 * one.num_vertices(), 3);
    s.positions.topRows(one.num_vertices()) = one.positions;
    s.positions.bottomRows(one.num_vertices()) =
        one.positions.rowwise() + Vec3(0.2, 0, 0).transpose();
    s.faces.resize(2 * one.num_faces(), 3);
    s.faces.topRows(one.num_faces()) = one.faces;
    s.faces.bottomRows(one.num_faces()) = one.faces.array() + static_cast<int>(one.num_vertices());
    for (Index f = one.num_faces(); f < s.num_faces(); ++f) reverse(s, f);
    const SurfaceRepair r = repair_surface(s);
    EXPECT_EQ(r.report.components, 2);
    EXPECT_TRUE(r.report.closed);
    EXPECT_EQ(r.report.flipped_triangles, one.num_faces());
    ASSERT_EQ(r.components.size(), 2u);
    EXPECT_NEAR(r.components[1].volume, enclosed_volume(one),
                kVolumeRelative * enclosed_volume(one));
    EXPECT_NEAR(enclosed_volume(r.surface), 2 * enclosed_volume(one),
                kVolumeRelative * enclosed_volume(one));
}

TEST(RepairSurface, ReportsANonOrientableStrip) {
    // A Moebius strip of 12 quads: no consistent orientation exists.
    constexpr int kQuads = 12;
    SurfaceMesh s;
    s.positions.resize(2 * kQuads, 3);
    for (int i = 0; i < kQuads; ++i) {
        const double t = 2 * std::numbers::pi * i / kQuads;
        for (int side = 0; side < 2; ++side) {
            const double w = side == 0 ? -0.01 : 0.01;
            const Vec3 p(std::cos(t) * (0.05 + w * std::cos(t / 2)),
                         std::sin(t) * (0.05 + w * std::cos(t / 2)), w * std::sin(t / 2));
            s.positions.row(2 * i + side) = p;
        }
    }
    s.faces.resize(2 * kQuads, 3);
    for (int i = 0; i < kQuads; ++i) {
        const int a = 2 * i, b = 2 * i + 1;
        // The last quad joins the first with its sides swapped (the half twist).
        const int c = i + 1 < kQuads ? 2 * (i + 1) : 1, d = i + 1 < kQuads ? 2 * (i + 1) + 1 : 0;
        s.faces.row(2 * i) << a, c, b;
        s.faces.row(2 * i + 1) << b, c, d;
    }
    const SurfaceRepair r = repair_surface(s);
    EXPECT_EQ(r.report.components, 1);
    EXPECT_EQ(r.report.orientation_conflicts, 1);
    EXPECT_FALSE(r.report.closed);
    EXPECT_EQ(r.report.boundary_edges, 2 * kQuads);
    EXPECT_NE(describe(r.report).find("non-orientable"), std::string::npos);
}

}  // namespace
}  // namespace bcid::mesh
