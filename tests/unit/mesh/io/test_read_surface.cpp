// Tests of read_surface: the SOFA surfaces, STL merging, triangulation and bad input.
#include <bcid/mesh/io/read_mesh.hpp>
#include <bcid/mesh/io/read_surface.hpp>
#include <bcid/mesh/io/write_surface.hpp>

#include "io_test_support.hpp"

#include <gtest/gtest.h>

namespace bcid::mesh::io::test {
namespace read_surface_test {
namespace {

constexpr double kExactTolerance = 1e-15;  // m, coordinates from short ASCII decimals
constexpr double kFloatRelative = 1e-6;    // relative, readers that store single precision

struct SofaSurface {
    const char* file;
    Index vertices;
    Index triangles;
    friend void PrintTo(const SofaSurface& c, std::ostream* os) { *os << c.file; }
};

class ReadSurfaceSofa : public ::testing::TestWithParam<SofaSurface> {};

TEST_P(ReadSurfaceSofa, HasTheCountsOfItsReadme) {
    const fs::path path = sofa_dir() / GetParam().file;
    if (!fs::exists(path)) GTEST_SKIP() << "shared SOFA data not found: " << path;
    const SurfaceMesh surface = read_surface(path, LengthUnit::Centimetre);
    EXPECT_EQ(surface.num_vertices(), GetParam().vertices);
    EXPECT_EQ(surface.num_faces(), GetParam().triangles);
    EXPECT_NO_THROW(check_surface(surface, path.string()));
}

INSTANTIATE_TEST_SUITE_P(ReadSurface, ReadSurfaceSofa,
                         ::testing::Values(SofaSurface{"liver.obj", 181, 274},
                                           SofaSurface{"liver-smooth.obj", 2194, 4384}),
                         [](const auto& test_info) {
                             return std::string(test_info.param.file) == "liver.obj"
                                        ? "liver"
                                        : "liver_smooth";
                         });

TEST(ReadSurface, LiverObjHasTheVerticesOfLiverMshInOrder) {
    const fs::path obj = sofa_dir() / "liver.obj";
    const fs::path msh = sofa_dir() / "liver.msh";
    if (!fs::exists(obj) || !fs::exists(msh)) GTEST_SKIP() << "shared SOFA data not found";
    if (msh_unavailable(msh)) GTEST_SKIP() << "built without Gmsh";
    const SurfaceMesh surface = read_surface(obj, LengthUnit::Centimetre);
    const TetMesh volume = read_mesh(msh, LengthUnit::Centimetre);
    ASSERT_EQ(surface.num_vertices(), volume.num_nodes());
    // vtkOBJReader stores single precision.
    EXPECT_LE((surface.positions - volume.rest_positions).cwiseAbs().maxCoeff(),
              kFloatRelative * volume.rest_positions.cwiseAbs().maxCoeff());
}

// The surface of the unit tet, each STL facet with its own copy of its corners.
constexpr const char* kAsciiStl =
    "solid tet\n"
    "facet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 0 1 0\nvertex 1 0 0\nendloop\n"
    "endfacet\n"
    "facet normal 0 -1 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 0 1\nendloop\n"
    "endfacet\n"
    "facet normal -1 0 0\nouter loop\nvertex 0 0 0\nvertex 0 0 1\nvertex 0 1 0\nendloop\n"
    "endfacet\n"
    "facet normal 1 1 1\nouter loop\nvertex 1 0 0\nvertex 0 1 0\nvertex 0 0 1\nendloop\n"
    "endfacet\n"
    "endsolid tet\n";

TEST(ReadSurface, AsciiStlMergesCoincidentCorners) {
    TempDir dir;
    write_text(dir / "tet.stl", kAsciiStl);
    const SurfaceMesh surface = read_surface(dir / "tet.stl", LengthUnit::Millimetre);
    EXPECT_EQ(surface.num_vertices(), 4);
    EXPECT_EQ(surface.num_faces(), 4);
    EXPECT_NO_THROW(check_closed_manifold(surface, "tet.stl"));
    EXPECT_NEAR(enclosed_volume(surface), 1e-9 / 6.0, 1e-24);
}

TEST(ReadSurface, TriangulatesPolygonsAndIgnoresLines) {
    TempDir dir;
    write_text(dir / "quad.obj",
               "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\nf 1 2 3 4\nl 1 5\n");
    const SurfaceMesh surface = read_surface(dir / "quad.obj");
    EXPECT_EQ(surface.num_vertices(), 5);
    EXPECT_EQ(surface.num_faces(), 2);
    EXPECT_NEAR(surface_area(surface), 1.0, kExactTolerance);
}

TEST(ReadSurface, ReadsLegacyVtkPolyData) {
    TempDir dir;
    write_text(dir / "strip.vtk",
               "# vtk DataFile Version 3.0\nstrip\nASCII\nDATASET POLYDATA\n"
               "POINTS 4 double\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n"
               "VERTICES 1 2\n1 0\nTRIANGLE_STRIPS 1 5\n4 0 1 2 3\n");
    const SurfaceMesh surface = read_surface(dir / "strip.vtk");
    EXPECT_EQ(surface.num_vertices(), 4);
    EXPECT_EQ(surface.num_faces(), 2);
    EXPECT_NEAR(surface_area(surface), 1.0, kExactTolerance);
}

TEST(ReadSurface, RejectsFilesWithoutTriangles) {
    TempDir dir;
    write_text(dir / "lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2 3\n");
    BCID_EXPECT_IO_ERROR(read_surface(dir / "lines.obj"), dir / "lines.obj", "no triangles");
}

TEST(ReadSurface, RejectsNonFiniteCoordinate) {
    TempDir dir;
    write_text(dir / "nan.vtk",
               "# vtk DataFile Version 3.0\nnan\nASCII\nDATASET POLYDATA\n"
               "POINTS 3 double\n0 0 0\n1 nan 0\n0 1 0\nPOLYGONS 1 4\n3 0 1 2\n");
    // The legacy reader refuses "nan" itself; a binary .vtp carries the NaN through.
    BCID_EXPECT_IO_ERROR(read_surface(dir / "nan.vtk"), dir / "nan.vtk", "nan");
    SurfaceMesh surface = octahedron();
    surface.positions(4, 2) = std::numeric_limits<double>::infinity();
    write_surface(dir / "inf.vtp", surface);
    BCID_EXPECT_IO_ERROR(read_surface(dir / "inf.vtp"), dir / "inf.vtp", "node 4");
}

TEST(ReadSurface, RejectsTruncatedAndMalformedFiles) {
    TempDir dir;
    write_text(dir / "tet.stl", kAsciiStl);
    write_truncated(dir / "tet.stl", dir / "half.stl");
    BCID_EXPECT_IO_ERROR(read_surface(dir / "half.stl"), dir / "half.stl", "");
    write_text(dir / "bad.vtp", "<VTKFile type=\"PolyData\"><Piece");
    BCID_EXPECT_IO_ERROR(read_surface(dir / "bad.vtp"), dir / "bad.vtp", "cannot read");
    write_text(dir / "bad.ply", "ply\nformat nonsense\n");
    BCID_EXPECT_IO_ERROR(read_surface(dir / "bad.ply"), dir / "bad.ply", "");
    write_text(dir / "bad.vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLY\n");
    BCID_EXPECT_IO_ERROR(read_surface(dir / "bad.vtk"), dir / "bad.vtk", "");
}

TEST(ReadSurface, RejectsMissingFileAndUnknownExtension) {
    TempDir dir;
    BCID_EXPECT_IO_ERROR(read_surface(dir / "absent.stl"), dir / "absent.stl", "no such file");
    write_text(dir / "surface.off", "OFF\n");
    BCID_EXPECT_IO_ERROR(read_surface(dir / "surface.off"), dir / "surface.off", ".stl, .obj");
}

}  // namespace
}  // namespace read_surface_test
}  // namespace bcid::mesh::io::test
