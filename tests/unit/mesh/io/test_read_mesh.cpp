// Tests of read_mesh: the SOFA meshes, tag mapping, cell filtering and bad input.
#include <bcid/mesh/io/read_mesh.hpp>
#include <bcid/mesh/io/write_mesh.hpp>

#include "io_test_support.hpp"

#include <gtest/gtest.h>

namespace bcid::mesh::io::test {
namespace read_mesh_test {
namespace {

constexpr double kExactTolerance = 1e-15;  // coordinates read from short ASCII decimals

struct SofaCase {
    const char* file;
    Index nodes;
    Index tets;
    friend void PrintTo(const SofaCase& c, std::ostream* os) { *os << c.file; }
};

class ReadMeshSofa : public ::testing::TestWithParam<SofaCase> {};

TEST_P(ReadMeshSofa, HasTheCountsOfItsReadme) {
    const fs::path path = sofa_dir() / GetParam().file;
    if (!fs::exists(path)) GTEST_SKIP() << "shared SOFA data not found: " << path;
    if (msh_unavailable(path)) GTEST_SKIP() << "built without Gmsh";
    const TetMesh mesh = read_mesh(path);
    EXPECT_EQ(mesh.num_nodes(), GetParam().nodes);
    EXPECT_EQ(mesh.num_tets(), GetParam().tets);
    Index unused = mesh.num_nodes();
    std::vector<char> used(static_cast<size_t>(mesh.num_nodes()), 0);
    for (Index i = 0; i < mesh.tets.size(); ++i)
        if (!used[static_cast<size_t>(mesh.tets.data()[i])]++) --unused;
    RecordProperty("nodes_unused_by_tets", static_cast<int>(unused));
    EXPECT_EQ(unused, 0) << GetParam().file << " has nodes used by no tet";
}

INSTANTIATE_TEST_SUITE_P(ReadMesh, ReadMeshSofa,
                         ::testing::Values(SofaCase{"liver.msh", 181, 596},
                                           SofaCase{"liver2.msh", 507, 1493},
                                           SofaCase{"cylinder.msh", 510, 2430},
                                           SofaCase{"truss_tetra.msh", 40, 54},
                                           SofaCase{"single_tetra.msh", 4, 1},
                                           SofaCase{"Armadillo_Tetra_4406.vtu", 1446, 4406}),
                         [](const auto& test_info) {
                             std::string name = test_info.param.file;
                             for (char& c : name)
                                 if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             return name;
                         });

TEST(ReadMesh, LiverInCentimetresIsAboutSixAndAHalfCentimetresLong) {
    const fs::path path = sofa_dir() / "liver.msh";
    if (!fs::exists(path)) GTEST_SKIP() << "shared SOFA data not found: " << path;
    if (msh_unavailable(path)) GTEST_SKIP() << "built without Gmsh";
    const TetMesh metres = read_mesh(path, LengthUnit::Metre);
    const TetMesh centimetres = read_mesh(path, LengthUnit::Centimetre);
    const Vec3 extent = centimetres.rest_positions.colwise().maxCoeff() -
                        centimetres.rest_positions.colwise().minCoeff();
    EXPECT_NEAR(extent.maxCoeff(), 0.065, 0.003);
    EXPECT_NEAR((centimetres.rest_positions - 0.01 * metres.rest_positions).norm(), 0.0, 1e-15);
    EXPECT_EQ(centimetres.tets, metres.tets);
}

TEST(ReadMesh, LiverTetsArePositivelyOriented) {
    const fs::path path = sofa_dir() / "liver.msh";
    if (!fs::exists(path)) GTEST_SKIP() << "shared SOFA data not found: " << path;
    if (msh_unavailable(path)) GTEST_SKIP() << "built without Gmsh";
    const TetMesh mesh = read_mesh(path, LengthUnit::Centimetre);
    for (Index t = 0; t < mesh.num_tets(); ++t)
        EXPECT_GT(signed_volume(mesh.rest_positions, mesh.tets, t), 0.0) << "tet " << t;
}

TEST(ReadMesh, Liver2KeepsFileOrderOverNonContiguousTags) {
    const fs::path path = sofa_dir() / "liver2.msh";
    if (!fs::exists(path)) GTEST_SKIP() << "shared SOFA data not found: " << path;
    if (msh_unavailable(path)) GTEST_SKIP() << "built without Gmsh";
    const TetMesh mesh = read_mesh(path);
    // First and last $NOD lines: tags 2 and 1393.
    EXPECT_NEAR(mesh.rest_positions(0, 0), 0.3708951229648599, kExactTolerance);
    EXPECT_NEAR(mesh.rest_positions(0, 2), -0.1604279814553062, kExactTolerance);
    EXPECT_EQ(mesh.tets.minCoeff(), 0);
    EXPECT_EQ(mesh.tets.maxCoeff(), 506);
}

#if BCID_WITH_GMSH

constexpr const char* kMsh22Header = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n";

// Tags 10, 20, 30, 40, 50: node 50 is only on a triangle, node 30 only on a line and a point.
std::string gapped_msh(const std::string& extra_element = "") {
    return std::string(kMsh22Header) +
           "$Nodes\n5\n10 0 0 0\n20 1 0 0\n30 0 1 0\n40 0 0 1\n50 1 1 1\n$EndNodes\n"
           "$Elements\n" +
           std::to_string(extra_element.empty() ? 4 : 5) +
           "\n1 4 2 0 1 10 20 30 40\n2 2 2 0 2 20 30 50\n3 1 2 0 3 10 30\n4 15 2 0 4 30\n" +
           extra_element + "$EndElements\n";
}

TEST(ReadMesh, MapsGappedTagsAndIgnoresLowerDimensionalCells) {
    TempDir dir;
    write_text(dir / "gapped.msh", gapped_msh());
    const TetMesh mesh = read_mesh(dir / "gapped.msh", LengthUnit::Millimetre);
    ASSERT_EQ(mesh.num_nodes(), 5);
    ASSERT_EQ(mesh.num_tets(), 1);
    EXPECT_EQ(mesh.tets.row(0), (Eigen::RowVector4i() << 0, 1, 2, 3).finished());
    EXPECT_NEAR(mesh.rest_positions(4, 1), 0.001, kExactTolerance);
}

// Gmsh merges NAME.opt after every file NAME it opens, as a .geo script (System runs a shell
// command): bcid's reader opens the mesh through a name of its own, so that a .opt beside the
// mesh neither runs nor changes the read (here it would scale the mesh by 1000).
TEST(ReadMesh, AnOptFileBesideAMshIsNotRun) {
    TempDir dir;
    write_text(dir / "gapped.msh", gapped_msh());
    const fs::path marker = dir / "ran";
    write_text(dir / "gapped.msh.opt", "System \"touch " + marker.string() + "\";\nMesh.ScalingFactor = 1000;\n");
    const TetMesh mesh = read_mesh(dir / "gapped.msh", LengthUnit::Millimetre);
    EXPECT_FALSE(fs::exists(marker));
    EXPECT_NEAR(mesh.rest_positions(4, 1), 0.001, kExactTolerance);
}

TEST(ReadMesh, RejectsOtherThreeDimensionalCellsInMsh) {
    TempDir dir;
    // Own elementary entity 7: Gmsh drops a quadratic tet that shares an entity with linear ones.
    write_text(dir / "quadratic.msh", gapped_msh("5 11 2 0 7 10 20 30 40 10 20 30 40 10 20\n"));
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "quadratic.msh"), dir / "quadratic.msh",
                         "wrong cell type: Tetrahedron 10");
    write_text(dir / "prism.msh", gapped_msh("5 6 2 0 1 10 20 30 40 50 10\n"));
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "prism.msh"), dir / "prism.msh", "wrong cell type");
    write_text(dir / "hex.msh", std::string(kMsh22Header) +
                                    "$Nodes\n8\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n5 0 0 1\n"
                                    "6 1 0 1\n7 1 1 1\n8 0 1 1\n$EndNodes\n$Elements\n1\n"
                                    "1 5 2 0 1 1 2 3 4 5 6 7 8\n$EndElements\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "hex.msh"), dir / "hex.msh", "Hexahedron");
}

TEST(ReadMesh, RejectsNonFiniteCoordinatesInMsh) {
    TempDir dir;
    std::string text = gapped_msh();
    text.replace(text.find("20 1 0 0"), 8, "20 nan 0 0");
    write_text(dir / "nan.msh", text);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "nan.msh"), dir / "nan.msh", "node 1 (tag 20)");
}

TEST(ReadMesh, RejectsUndefinedNodeTagsInMsh) {
    TempDir dir;
    std::string text = gapped_msh();
    text.replace(text.find("10 20 30 40"), 11, "10 20 30 99");
    write_text(dir / "undefined.msh", text);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "undefined.msh"), dir / "undefined.msh", "99");
}

TEST(ReadMesh, RejectsMshWithoutTets) {
    TempDir dir;
    write_text(dir / "surface.msh", std::string(kMsh22Header) +
                                        "$Nodes\n3\n1 0 0 0\n2 1 0 0\n3 0 1 0\n$EndNodes\n"
                                        "$Elements\n1\n1 2 2 0 1 1 2 3\n$EndElements\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "surface.msh"), dir / "surface.msh", "no tetrahedra");
}

TEST(ReadMesh, RejectsTruncatedAndMalformedMsh) {
    TempDir dir;
    write_mesh(dir / "grid.msh", grid_mesh(2, 0.01), {}, {4.1, false});
    write_truncated(dir / "grid.msh", dir / "half.msh");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "half.msh"), dir / "half.msh", "cannot read");
    write_text(dir / "header.msh", "$MeshFormat\nnot a version\n$EndMeshFormat\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "header.msh"), dir / "header.msh", "cannot read");
    write_text(dir / "garbage.msh", "this is not a mesh\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "garbage.msh"), dir / "garbage.msh", "cannot read");
    // Gmsh must still work after its errors.
    EXPECT_EQ(read_mesh(dir / "grid.msh").num_tets(), 48);
}

#else

TEST(ReadMesh, MshNeedsGmsh) {
    TempDir dir;
    write_text(dir / "any.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "any.msh"), dir / "any.msh", "built without Gmsh");
    BCID_EXPECT_IO_ERROR(write_mesh(dir / "out.msh", cube_five_tets()), dir / "out.msh",
                         "built without Gmsh");
    EXPECT_FALSE(fs::exists(dir / "out.msh"));
}

#endif

// A legacy file with a vertex, a line, a triangle and a tet: only the tet is kept.
constexpr const char* kLegacyMixed =
    "# vtk DataFile Version 3.0\nmixed\nASCII\nDATASET UNSTRUCTURED_GRID\n"
    "POINTS 4 double\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
    "CELLS 4 14\n1 0\n2 0 1\n3 0 1 2\n4 0 1 2 3\nCELL_TYPES 4\n1\n3\n5\n10\n";

TEST(ReadMesh, LegacyVtkKeepsOnlyTets) {
    TempDir dir;
    write_text(dir / "mixed.vtk", kLegacyMixed);
    const TetMesh mesh = read_mesh(dir / "mixed.vtk", LengthUnit::Centimetre);
    EXPECT_EQ(mesh.num_nodes(), 4);
    ASSERT_EQ(mesh.num_tets(), 1);
    EXPECT_NEAR(mesh.rest_positions(3, 2), 0.01, kExactTolerance);
}

TEST(ReadMesh, RejectsOutOfRangeIndexInVtk) {
    TempDir dir;
    std::string text = kLegacyMixed;
    text.replace(text.find("4 0 1 2 3"), 9, "4 0 1 2 9");
    write_text(dir / "range.vtk", text);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "range.vtk"), dir / "range.vtk", "node 9");
}

TEST(ReadMesh, RejectsHexahedronInVtu) {
    TempDir dir;
    write_text(dir / "hex.vtk",
               "# vtk DataFile Version 3.0\nhex\nASCII\nDATASET UNSTRUCTURED_GRID\n"
               "POINTS 8 double\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
               "CELLS 1 9\n8 0 1 2 3 4 5 6 7\nCELL_TYPES 1\n12\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "hex.vtk"), dir / "hex.vtk", "vtkHexahedron");
    // The same cell in XML, as another tool would write it.
    write_text(dir / "hex.vtu",
               "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\"><UnstructuredGrid>"
               "<Piece NumberOfPoints=\"8\" NumberOfCells=\"1\"><Points>"
               "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">"
               "0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1</DataArray></Points><Cells>"
               "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 2 3 4 5 6 7"
               "</DataArray><DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">8"
               "</DataArray><DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">12"
               "</DataArray></Cells></Piece></UnstructuredGrid></VTKFile>\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "hex.vtu"), dir / "hex.vtu", "wrong cell type");
}

TEST(ReadMesh, RejectsNonFiniteCoordinateInVtu) {
    TempDir dir;
    TetMesh mesh = cube_five_tets();
    mesh.rest_positions(6, 1) = std::numeric_limits<double>::quiet_NaN();
    write_mesh(dir / "nan.vtu", mesh);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "nan.vtu"), dir / "nan.vtu", "node 6");
}

TEST(ReadMesh, RejectsTruncatedAndMalformedVtkFiles) {
    TempDir dir;
    write_mesh(dir / "grid.vtu", grid_mesh(2, 0.01));
    write_truncated(dir / "grid.vtu", dir / "half.vtu");  // cut inside its appended data
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "half.vtu"), dir / "half.vtu", "cut short");
    write_text(dir / "header.vtu", "<VTKFile type=\"UnstructuredGrid\"><Broken");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "header.vtu"), dir / "header.vtu", "cannot read");
    write_mesh(dir / "grid.vtk", grid_mesh(2, 0.01));
    write_truncated(dir / "grid.vtk", dir / "half.vtk");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "half.vtk"), dir / "half.vtk", "");
    write_text(dir / "header.vtk", "# not vtk\nmixed\nASCII\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "header.vtk"), dir / "header.vtk", "");
}

TEST(ReadMesh, RejectsMissingFileAndUnknownExtension) {
    TempDir dir;
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "absent.vtu"), dir / "absent.vtu", "no such file");
    write_text(dir / "mesh.off", "OFF\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "mesh.off"), dir / "mesh.off", ".msh, .vtk, .vtu");
}

}  // namespace
}  // namespace read_mesh_test
}  // namespace bcid::mesh::io::test
