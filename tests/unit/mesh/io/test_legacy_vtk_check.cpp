// Tests of check_legacy_vtk: files VTK's legacy reader would trust and crash on are refused
// (through read_mesh and read_surface), files bcid writes pass.
#include <bcid/mesh/io/legacy_vtk_check.hpp>

#include <bcid/mesh/io/read_mesh.hpp>
#include <bcid/mesh/io/read_surface.hpp>
#include <bcid/mesh/io/write_mesh.hpp>

#include "io_test_support.hpp"

#include <gtest/gtest.h>

namespace bcid::mesh::io::test {
namespace {

using detail::check_legacy_vtk;
using detail::LegacyDataset;

constexpr const char* kTetHeader =
    "# vtk DataFile Version 4.2\ntet\nASCII\nDATASET UNSTRUCTURED_GRID\n"
    "POINTS 4 double\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n";

// The bytes of a binary legacy .vtk of a 2 x 2 x 2 grid (27 nodes) as bcid writes it.
std::string grid_vtk_bytes(const TempDir& dir) {
    write_mesh(dir / "grid.vtk", grid_mesh(2, 0.01));
    std::ifstream in(dir / "grid.vtk", std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(LegacyVtkCheck, PassesFilesBcidWrites) {
    TempDir dir;
    write_mesh(dir / "grid.vtk", grid_mesh(2, 0.01));
    EXPECT_NO_THROW(check_legacy_vtk(dir / "grid.vtk", LegacyDataset::UnstructuredGrid));
    write_text(dir / "triangle.vtk",
               "# vtk DataFile Version 3.0\ntriangle\nASCII\nDATASET POLYDATA\n"
               "POINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 1 4\n3 0 1 2\n"
               "CELL_DATA 1\nFIELD FieldData 1\nlabel 1 1 int\n7\n");
    EXPECT_EQ(read_surface(dir / "triangle.vtk").num_faces(), 1);
    write_text(dir / "tet.vtk", std::string(kTetHeader) +
                                    "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n"
                                    "POINT_DATA 4\nSCALARS s float 1\nLOOKUP_TABLE default\n"
                                    "1 2 3 4\nVECTORS v double\n0 0 0 1 1 1 2 2 2 3 3 3\n");
    EXPECT_EQ(read_mesh(dir / "tet.vtk").num_tets(), 1);
}

// The crash the mutation fuzzer found: a cell's stored size past the end of the cell list.
TEST(LegacyVtkCheck, RefusesABinaryCellSizePastItsList) {
    TempDir dir;
    std::string bytes = grid_vtk_bytes(dir);
    const size_t cells = bytes.find("\nCELLS ");
    ASSERT_NE(cells, std::string::npos);
    const size_t data = bytes.find('\n', cells + 1) + 1;
    bytes.replace(data, 4, std::string("\x7f\xff\xff\xff", 4));
    write_text(dir / "mutated.vtk", bytes);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "mutated.vtk"), dir / "mutated.vtk",
                         "cell 0 declares 2147483647 nodes");
    bytes.replace(data, 4, std::string("\xff\xff\xff\xfe", 4));
    write_text(dir / "negative.vtk", bytes);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "negative.vtk"), dir / "negative.vtk",
                         "cell 0 declares -2 nodes");
}

TEST(LegacyVtkCheck, RefusesCountsTheFileCannotHold) {
    TempDir dir;
    std::string bytes = grid_vtk_bytes(dir);
    const size_t points = bytes.find("POINTS 27 ");
    ASSERT_NE(points, std::string::npos);
    bytes.replace(points, 9, "POINTS 2700");
    write_text(dir / "points.vtk", bytes);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "points.vtk"), dir / "points.vtk", "bytes are left");
    // 100 million tets are refused from the header, whatever the file holds.
    write_text(dir / "huge.vtk", std::string(kTetHeader) + "CELLS 100000000 500000000\n4 0 1 2 3\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "huge.vtk"), dir / "huge.vtk", "more than bcid reads");
    write_text(dir / "negative.vtk", std::string(kTetHeader) + "CELLS -1 5\n4 0 1 2 3\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "negative.vtk"), dir / "negative.vtk", "negative count");
    write_text(dir / "short.vtk", std::string(kTetHeader) + "CELLS 2 10\n4 0 1 2 3\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "short.vtk"), dir / "short.vtk", "ends in the list");
}

TEST(LegacyVtkCheck, RefusesCellListsThatDoNotAddUp) {
    TempDir dir;
    write_text(dir / "sizes.vtk", std::string(kTetHeader) + "CELLS 1 6\n4 0 1 2 3 0\n"
                                                              "CELL_TYPES 1\n10\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "sizes.vtk"), dir / "sizes.vtk", "use 5 values");
    write_text(dir / "types.vtk", std::string(kTetHeader) + "CELLS 1 5\n4 0 1 2 3\n"
                                                              "CELL_TYPES 2\n10 10\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "types.vtk"), dir / "types.vtk", "CELL_TYPES lists 2");
    write_text(dir / "polyhedron.vtk", std::string(kTetHeader) + "CELLS 1 5\n4 0 1 2 3\n"
                                                                   "CELL_TYPES 1\n42\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "polyhedron.vtk"), dir / "polyhedron.vtk", "type 42");
    // File version 5: offsets and connectivity.
    const std::string v5 =
        "# vtk DataFile Version 5.1\ntet\nASCII\nDATASET UNSTRUCTURED_GRID\n"
        "POINTS 4 double\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
    write_text(dir / "v5.vtk", v5 + "CELLS 2 4\nOFFSETS vtktypeint64\n0 4\n"
                                    "CONNECTIVITY vtktypeint64\n0 1 2 3\nCELL_TYPES 1\n10\n");
    EXPECT_EQ(read_mesh(dir / "v5.vtk").num_tets(), 1);
    write_text(dir / "offsets.vtk", v5 + "CELLS 2 4\nOFFSETS vtktypeint64\n0 9\n"
                                         "CONNECTIVITY vtktypeint64\n0 1 2 3\nCELL_TYPES 1\n10\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "offsets.vtk"), dir / "offsets.vtk", "offset 1 is 9");
}

TEST(LegacyVtkCheck, RefusesBadHeadersSectionsAndDatasets) {
    TempDir dir;
    write_text(dir / "magic.vtk", "# vtk Data\nx\nASCII\nDATASET UNSTRUCTURED_GRID\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "magic.vtk"), dir / "magic.vtk", "first line");
    write_text(dir / "format.vtk", "# vtk DataFile Version 4.2\nx\nTEXT\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "format.vtk"), dir / "format.vtk", "not ASCII or BINARY");
    write_text(dir / "section.vtk", std::string(kTetHeader) + "SPHERES 1\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "section.vtk"), dir / "section.vtk", "unknown section");
    write_text(dir / "type.vtk", "# vtk DataFile Version 4.2\nx\nASCII\nDATASET UNSTRUCTURED_GRID\n"
                                 "POINTS 1 quaternion\n0 0 0\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "type.vtk"), dir / "type.vtk", "unsupported data type");
    write_mesh(dir / "grid.vtk", grid_mesh(1, 0.01));
    BCID_EXPECT_IO_ERROR(read_surface(dir / "grid.vtk"), dir / "grid.vtk", "expected polydata");
}

// ASCII values must be what VTK's stream reads without failing: a value it refuses leaves the
// stream failed, and VTK then loops for ever in METADATA (a fuzz finding) or misreads the rest.
TEST(LegacyVtkCheck, RefusesAsciiValuesVtksStreamCannotRead) {
    TempDir dir;
    const std::string head = "# vtk DataFile Version 4.2\ntet\nASCII\nDATASET UNSTRUCTURED_GRID\n";
    const std::string cells = "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n";
    const auto with_points = [&](const std::string& name, const std::string& values) {
        write_text(dir / name, head + "POINTS 4 float\n" + values + "\n" + cells);
        return dir / name;
    };
    EXPECT_EQ(read_mesh(with_points("ok.vtk", "+0 0. .0 1e0 1.5E-3 0 -0 1 0 0 0 1e-45")).num_tets(), 1);
    BCID_EXPECT_IO_ERROR(read_mesh(with_points("joined.vtk", "0 0 0-.5 1 0 0 0 1 0 0 0 1")),
                         dir / "joined.vtk", "POINTS: '0-.5' is not a float value");
    BCID_EXPECT_IO_ERROR(read_mesh(with_points("nan.vtk", "0 0 nan 1 0 0 0 1 0 0 0 1")),
                         dir / "nan.vtk", "'nan' is not a float value");
    BCID_EXPECT_IO_ERROR(read_mesh(with_points("hex.vtk", "0 0 0x1 1 0 0 0 1 0 0 0 1")),
                         dir / "hex.vtk", "'0x1' is not a float value");
    BCID_EXPECT_IO_ERROR(read_mesh(with_points("overflow.vtk", "0 0 1e39 1 0 0 0 1 0 0 0 1")),
                         dir / "overflow.vtk", "'1e39' is not a float value");
    BCID_EXPECT_IO_ERROR(read_mesh(with_points("exponent.vtk", "0 0 1e 1 0 0 0 1 0 0 0 1")),
                         dir / "exponent.vtk", "'1e' is not a float value");
    // Integers: decimal, in the declared type's range.
    const std::string tet = head + "POINTS 4 double\n0 0 0 1 0 0 0 1 0 0 0 1\n" + cells + "CELL_DATA 1\n";
    write_text(dir / "short.vtk", tet + "SCALARS s short 1\nLOOKUP_TABLE default\n40000\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "short.vtk"), dir / "short.vtk", "'40000' is not a short value");
    write_text(dir / "int.vtk", tet + "SCALARS s int 1\nLOOKUP_TABLE default\n1.5\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "int.vtk"), dir / "int.vtk", "'1.5' is not a int value");
    write_text(dir / "int_ok.vtk", tet + "SCALARS s int 1\nLOOKUP_TABLE default\n-7\n");
    EXPECT_EQ(read_mesh(dir / "int_ok.vtk").num_tets(), 1);
    // METADATA values are read by the same stream.
    write_text(dir / "metadata.vtk", head + "POINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 1\nMETADATA\n"
                                            "INFORMATION 1\nNAME L2_NORM_RANGE LOCATION vtkDataArray\n"
                                            "DATA 2 0 x\n\n" + cells);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "metadata.vtk"), dir / "metadata.vtk",
                         "METADATA DATA: 'x' is not a double value");
    // A word longer than VTK's 256-byte buffer.
    write_text(dir / "long.vtk", head + "POINTS 4 float\n0 0 0 1 0 0 0 1 0 0 0 1\n" + cells +
                                     "POINT_DATA 4\nSCALARS " + std::string(300, 'n') +
                                     " float 1\nLOOKUP_TABLE default\n1 2 3 4\n");
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "long.vtk"), dir / "long.vtk", "a word of 300 characters");
}

// Before binary data VTK reads the rest of the line into 256 bytes: a longer rest fails its
// stream, the cell list is never read and VTK walked the uninitialised buffer (the CI fuzz
// step's finding, a segfault in vtkCellArray::AppendLegacyFormat).
TEST(LegacyVtkCheck, RefusesABinaryHeaderLineVtkCannotSkip) {
    TempDir dir;
    std::string bytes = grid_vtk_bytes(dir);
    const size_t cells = bytes.find("\nCELLS ");
    ASSERT_NE(cells, std::string::npos);
    const size_t end = bytes.find('\n', cells + 1);
    std::string padded = bytes;
    padded.insert(end, std::string(255, ' '));
    write_text(dir / "padded.vtk", padded);
    EXPECT_EQ(read_mesh(dir / "padded.vtk").num_tets(), read_mesh(dir / "grid.vtk").num_tets());
    std::string long_line = bytes;
    long_line.insert(end, std::string(256, ' '));
    write_text(dir / "long.vtk", long_line);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "long.vtk"), dir / "long.vtk",
                         "256 characters after the last word");
    // A binary section whose header line ends the file, even with nothing to read.
    const std::string polydata = "# vtk DataFile Version 4.2\nt\nBINARY\nDATASET POLYDATA\n"
                                 "POINTS 0 float\n\n";
    write_text(dir / "ends.vtk", polydata + "POLYGONS 0 0");
    BCID_EXPECT_IO_ERROR(read_surface(dir / "ends.vtk"), dir / "ends.vtk",
                         "the file ends before the binary data");
}

// VTK ends a METADATA block at a line empty as a C string: one that starts with a NUL byte
// too (the fuzz finding: VTK then read as cells what the scan had taken for metadata, and
// leaked); COMPONENT_NAMES takes one line per component, whatever it holds.
TEST(LegacyVtkCheck, MetadataEndsWhereVtkEndsIt) {
    const fs::path finding =
        fs::path(config::kTestDataDir) / "fuzz_findings" / "mesh_vtk-metadata-nul-line.vtk";
    BCID_EXPECT_IO_ERROR(read_mesh(finding), finding, "a METADATA line holds a NUL byte");
    TempDir dir;
    const std::string points = "# vtk DataFile Version 4.2\ntet\nASCII\nDATASET UNSTRUCTURED_GRID\n"
                               "POINTS 4 double\n0 0 0 1 0 0 0 1 0 0 0 1\n";
    const std::string cells = "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n";
    // Three component names, the second blank: VTK reads all three, then the block goes on.
    write_text(dir / "names.vtk", points + "METADATA\nCOMPONENT_NAMES\nx\n\nz\n\n" + cells);
    EXPECT_EQ(read_mesh(dir / "names.vtk").num_tets(), 1);
    // A line of spaces does not end the block for VTK; the empty line after it does.
    write_text(dir / "spaces.vtk", points + "METADATA\n   \n\n" + cells);
    EXPECT_EQ(read_mesh(dir / "spaces.vtk").num_tets(), 1);
    std::string nul = points + "METADATA\nINFORMATION 0\n" + std::string(1, '\0') + "x\n\n" + cells;
    write_text(dir / "nul.vtk", nul);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "nul.vtk"), dir / "nul.vtk", "NUL byte");
}

}  // namespace
}  // namespace bcid::mesh::io::test
