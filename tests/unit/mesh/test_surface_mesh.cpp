#include <bcid/mesh/surface_mesh.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

namespace bcid::mesh {
namespace {

SurfaceMesh tetra_surface() {
    SurfaceMesh s;
    s.positions.resize(4, 3);
    s.positions << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
    s.faces.resize(4, 3);
    s.faces << 1, 2, 3, 0, 3, 2, 0, 1, 3, 0, 2, 1;
    return s;
}

TEST(SurfaceMesh, AreaAndVolumeOfATetrahedronSurface) {
    const SurfaceMesh s = tetra_surface();
    EXPECT_NEAR(surface_area(s), 1.5 + std::sqrt(3.0) / 2.0, 1e-14);
    EXPECT_NEAR(enclosed_volume(s), 1.0 / 6.0, 1e-14);
    EXPECT_NO_THROW(check_closed_manifold(s, "t.stl"));
}

TEST(SurfaceMesh, OpenAndInconsistentSurfacesAreErrors) {
    SurfaceMesh open = tetra_surface();
    open.faces.conservativeResize(3, 3);
    EXPECT_THROW(check_closed_manifold(open, "open.stl"), Error);
    SurfaceMesh flipped = tetra_surface();
    std::swap(flipped.faces(0, 0), flipped.faces(0, 1));
    EXPECT_THROW(check_closed_manifold(flipped, "flipped.stl"), Error);
    // Two tetrahedra sharing only a vertex: edge-manifold, vertex non-manifold.
    SurfaceMesh bowtie = tetra_surface();
    bowtie.positions.conservativeResize(7, 3);
    bowtie.positions.bottomRows(3) << -1, 0, 0, 0, -1, 0, 0, 0, -1;
    bowtie.faces.conservativeResize(8, 3);
    bowtie.faces.bottomRows(4) << 4, 6, 5, 0, 5, 6, 0, 6, 4, 0, 4, 5;
    try {
        check_closed_manifold(bowtie, "bowtie.stl");
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("non-manifold"), std::string::npos) << e.what();
    }
    // It is closed and consistently oriented, pinched at vertex 0 alone.
    EXPECT_NO_THROW(check_closed(bowtie, "bowtie.stl"));
    EXPECT_EQ(pinched_vertices(bowtie), std::vector<Index>{0});
    EXPECT_TRUE(pinched_vertices(tetra_surface()).empty());
    EXPECT_THROW(check_closed(open, "open.stl"), Error);
    EXPECT_THROW(check_closed(flipped, "flipped.stl"), Error);
}

}  // namespace
}  // namespace bcid::mesh
