// Tests of check_stl and check_obj (through read_surface), and of the files the fuzzers found
// crashing, hanging or exhausting memory in VTK's surface readers: each is now a bcid::Error.
#include <bcid/mesh/io/read_surface.hpp>
#include <bcid/mesh/io/read_target.hpp>

#include "io_test_support.hpp"

#include <gtest/gtest.h>

#include <fstream>

namespace bcid::mesh::io::test {
namespace {

fs::path finding(const std::string& name) {
    return fs::path(config::kTestDataDir) / "fuzz_findings" / name;
}

TEST(SurfaceFileCheck, ObjIndicesMustReferToWhatTheFileDefines) {
    TempDir dir;
    const std::string vertices = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\n";
    write_text(dir / "ok.obj", vertices + "f 1//1 2//1 3//1\n");
    EXPECT_EQ(read_surface(dir / "ok.obj").num_faces(), 1);
    write_text(dir / "vertex.obj", vertices + "f 1 2 4\n");
    BCID_EXPECT_IO_ERROR(read_surface(dir / "vertex.obj"), dir / "vertex.obj", "vertex index 4");
    write_text(dir / "texture.obj", vertices + "f 1/1 2/1 3/1\n");
    BCID_EXPECT_IO_ERROR(read_surface(dir / "texture.obj"), dir / "texture.obj",
                         "line 5: texture coordinate index 1 is outside 1..0");
    write_text(dir / "relative.obj", vertices + "f -1 -2 -3\n");
    BCID_EXPECT_IO_ERROR(read_surface(dir / "relative.obj"), dir / "relative.obj", "relative");
}

TEST(SurfaceFileCheck, BinaryStlCountMustFitTheFile) {
    TempDir dir;
    std::string bytes(84 + 50, '\0');
    bytes[80] = 2;  // two triangles declared, one stored
    bytes[84 + 12] = static_cast<char>(0x80);
    write_text(dir / "short.stl", bytes);
    BCID_EXPECT_IO_ERROR(read_surface(dir / "short.stl"), dir / "short.stl",
                         "declares 2 triangles, the file holds 1");
}

TEST(SurfaceFileCheck, PlyAsciiLinesMustHoldTheirElement) {
    TempDir dir;
    write_text(dir / "short.ply",
               "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
               "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
               "end_header\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n");
    BCID_EXPECT_IO_ERROR(read_surface(dir / "short.ply"), dir / "short.ply",
                         "line 2 has fewer values");
}

TEST(SurfaceFileCheck, LegacyMetadataMustHoldTheKeysItDeclares) {
    TempDir dir;
    write_text(dir / "metadata.vtk",
               "# vtk DataFile Version 4.2\nm\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n"
               "0 0 0 1 0 0 0 1 0\nMETADATA\nINFORMATION 2\nNAME A LOCATION B\nDATA 1 5\n\n"
               "POLYGONS 1 4\n3 0 1 2\n");
    BCID_EXPECT_IO_ERROR(read_surface(dir / "metadata.vtk"), dir / "metadata.vtk",
                         "2 information keys, 2 lines follow");
}

// The fuzzers' findings: a null texture-coordinate array dereferenced (OBJ), a null word
// dereferenced (PLY), an element looked up that a NUL byte hid (PLY), a file version VTK
// misreads (.vtk), a binary list past the file's end (PLY, freed twice), 1.9 billion triangles allocated (STL), an endless METADATA loop (.vtk),
// a face index past the vertices (PLY: vtkPLYReader built the cell before any check; a segfault),
// an element count read by atoi from "8zproperty" for an element without properties (PLY:
// vtkPLY::ply_close freed a pointer it never allocated; a segfault), a POINTS value VTK's stream
// cannot read, after which VTK looped for ever in METADATA (.vtk), a binary cell list whose
// header line ends the file (VTK read on after closing it: a segfault, .vtk), a data word
// "vertex_index0" that vtkPLY rewrites in place (a segfault, PLY), a last header line
// "end_headerrr" (vtkPLY read the data as header and freed what it never allocated), a METADATA
// line that starts with a NUL byte, which VTK takes for the block's end (.vtk: VTK then read
// cells our scan had taken for metadata; a segfault), a PLY header with two format lines, a
// property line of extra words and an element name holding "vertex_index" (a segfault in
// vtkPLYReader building cells; vtkPLY leaked on another such header), an ASCII PLY whose last
// line has no newline (vtkPLY freed its element twice), a PLY element besides vertex and face
// (vtkPLYReader misread the layout: a segfault), a VTK XML block table whose last block is
// longer than its blocks (a division by zero in VTK); a PLY header with a form feed between
// words (vtkPLY read one word where the check read two: a segfault in find_element) and
// appended base64 data with NUL bytes in it (VTK read its block table from other bytes: a
// segfault in vtkXMLDataParser::ReadBlock), a vertical tab between two ASCII PLY values (the
// line came up short for vtkPLY: a segfault in strtol), compressed points declared but no block
// to hold them (VTK read a block past its table: a null dereference in ReadBlock), all from
// 1 million runs on 2026-12-20.
TEST(SurfaceFileCheck, FuzzFindingsAreErrors) {
    for (const char* name :
         {"surface_obj-texture-index-without-vt.obj", "surface_ply-ascii-line-short.ply",
          "surface_stl-triangle-count.stl", "surface_vtk-metadata-information-count.vtk",
          "surface_ply-nul-in-header.ply", "surface_vtk-file-version.vtk",
          "surface_ply-binary-double-free.ply", "surface_ply-nul-in-data.ply",
          "surface_obj-trailing-slash.obj", "surface_vtk-metadata-key-line.vtk",
          "surface_ply-face-without-indices.ply", "surface_ply-face-index.ply",
          "surface_ply-element-count-word.ply", "surface_vtk-points-value-stream-fails.vtk",
          "surface_vtk-binary-cells-at-end.vtk", "surface_ply-vertex-index-word.ply",
          "surface_ply-end-header-word.ply", "surface_vtk-metadata-nul-line.vtk",
          "surface_ply-header-words.ply", "surface_ply-header-leak.ply",
          "surface_ply-last-line-unended.ply", "surface_ply-other-element.ply",
          "surface_vtp-last-block-longer.vtp", "surface_ply-form-feed-in-header.ply",
          "surface_vtp-nul-in-base64.vtp", "surface_ply-vertical-tab-in-data.ply",
          "surface_vtp-points-without-blocks.vtp", "surface_ply-no-format-line.ply",
          "surface_ply-empty-header-line.ply"}) {
        BCID_EXPECT_IO_ERROR(read_surface(finding(name)), finding(name), "");
        BCID_EXPECT_IO_ERROR(read_target(finding(name)), finding(name), "");
    }
}

// A PLY header without a format line: vtkPLY reads the body as binary whatever it is (the
// surface_ply finding of 2026-12-23, after 110,771 executions: face indices read from ASCII
// text, a segfault), so it is refused; the same file with its format line reads.
TEST(SurfaceFileCheck, PlyHeaderNeedsAFormatLine) {
    BCID_EXPECT_IO_ERROR(read_surface(finding("surface_ply-no-format-line.ply")),
                         finding("surface_ply-no-format-line.ply"), "the PLY header has no format line");
    const fs::path dir = fs::temp_directory_path() / "bcid_ply_format_line";
    fs::create_directories(dir);
    const std::string body = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                             "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                             "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    // And an empty header line (the finding after 569,098 executions: a bad free in ply_close).
    BCID_EXPECT_IO_ERROR(read_surface(finding("surface_ply-empty-header-line.ply")),
                         finding("surface_ply-empty-header-line.ply"), "the PLY header has an empty line");
    std::ofstream(dir / "with.ply") << "ply\nformat ascii 1.0\n" << body;
    std::ofstream(dir / "without.ply") << "ply\n" << body;
    EXPECT_EQ(read_surface(dir / "with.ply").num_faces(), 1);
    BCID_EXPECT_IO_ERROR(read_surface(dir / "without.ply"), dir / "without.ply", "the PLY header has no format line");
    fs::remove_all(dir);
}

// Control bytes in a PLY header are refused by name, but CRLF line ends (which VTK reads) pass.
TEST(SurfaceFileCheck, PlyHeaderControlBytes) {
    const fs::path dir = fs::temp_directory_path() / "bcid_ply_control_bytes";
    fs::create_directories(dir);
    const auto ply = [](const std::string& eol, const std::string& sep) {
        return "ply" + eol + "format ascii 1.0" + eol + "element vertex 3" + eol + "property" + sep + "float x" + eol +
               "property float y" + eol + "property float z" + eol + "element face 1" + eol +
               "property list uchar int vertex_indices" + eol + "end_header" + eol + "0 0 0" + eol + "1 0 0" + eol +
               "0 1 0" + eol + "3 0 1 2" + eol;
    };
    std::ofstream(dir / "crlf.ply", std::ios::binary) << ply("\r\n", " ");
    EXPECT_EQ(read_surface(dir / "crlf.ply").faces.rows(), 1);
    std::ofstream(dir / "tab.ply", std::ios::binary) << ply("\n", "\t");
    EXPECT_EQ(read_surface(dir / "tab.ply").faces.rows(), 1);
    std::ofstream(dir / "ff.ply", std::ios::binary) << ply("\n", "\f");
    BCID_EXPECT_IO_ERROR(read_surface(dir / "ff.ply"), dir / "ff.ply", "control byte 0x0c");
    std::ofstream(dir / "vt.ply", std::ios::binary) << ply("\n", "\v");
    BCID_EXPECT_IO_ERROR(read_surface(dir / "vt.ply"), dir / "vt.ply", "control byte 0x0b");
    std::string data_vt = ply("\n", " ");
    data_vt.replace(data_vt.rfind("0 1 2"), 5, "0 1\v2");
    std::ofstream(dir / "data_vt.ply", std::ios::binary) << data_vt;
    BCID_EXPECT_IO_ERROR(read_surface(dir / "data_vt.ply"), dir / "data_vt.ply", "ASCII PLY data holds the control byte 0x0b");
    fs::remove_all(dir);
}

// Face indices are checked against the vertex count, in ASCII and binary files alike.
TEST(SurfaceFileCheck, PlyFaceIndicesNameVertices) {
    const fs::path dir = fs::temp_directory_path() / "bcid_ply_face_index";
    fs::create_directories(dir);
    const std::string header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                               "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                               "0 0 0\n1 0 0\n0 1 0\n";
    std::ofstream(dir / "ok.ply") << header << "3 0 1 2\n";
    EXPECT_NO_THROW(read_surface(dir / "ok.ply"));
    std::ofstream(dir / "past.ply") << header << "3 0 1 3\n";
    BCID_EXPECT_IO_ERROR(read_surface(dir / "past.ply"), dir / "past.ply", "names vertex 3, the file has 3 vertices");
    std::ofstream(dir / "negative.ply") << header << "3 0 -1 2\n";
    BCID_EXPECT_IO_ERROR(read_surface(dir / "negative.ply"), dir / "negative.ply", "names vertex -1");
    fs::remove_all(dir);
}

// An element line is exactly a name and a count; each element has properties and its own name.
TEST(SurfaceFileCheck, PlyElementLinesAreNameAndCount) {
    TempDir dir;
    const std::string vertex = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                               "property float y\nproperty float z\n";
    const std::string face = "element face 1\nproperty list uchar int vertex_indices\n";
    const std::string data = "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    write_text(dir / "ok.ply", vertex + face + data);
    EXPECT_EQ(read_surface(dir / "ok.ply").num_faces(), 1);
    write_text(dir / "word.ply", vertex + "element face 1x\nproperty list uchar int vertex_indices\n" + data);
    BCID_EXPECT_IO_ERROR(read_surface(dir / "word.ply"), dir / "word.ply",
                         "PLY element line 'element face 1x' is not 'element <name> <count>'");
    write_text(dir / "extra.ply", vertex + "element face 1 2\nproperty list uchar int vertex_indices\n" + data);
    BCID_EXPECT_IO_ERROR(read_surface(dir / "extra.ply"), dir / "extra.ply",
                         "PLY header line 'element face 1 2' has 4 words, not 3");
    write_text(dir / "property.ply", vertex + "element face 1\nproperty list uchar int vertex_indices x\n" + data);
    BCID_EXPECT_IO_ERROR(read_surface(dir / "property.ply"), dir / "property.ply", "has 6 words, not 5");
    write_text(dir / "formats.ply", vertex + "format ascii 1.0\n" + face + data);
    BCID_EXPECT_IO_ERROR(read_surface(dir / "formats.ply"), dir / "formats.ply", "two format lines");
    write_text(dir / "same.ply", vertex + "property float x\n" + face + data);
    BCID_EXPECT_IO_ERROR(read_surface(dir / "same.ply"), dir / "same.ply",
                         "PLY element 'vertex' has two properties named 'x'");
    write_text(dir / "hidden.ply", vertex + "element face 1\nproperty list uchar int myvertex_indexes\n" + data);
    BCID_EXPECT_IO_ERROR(read_surface(dir / "hidden.ply"), dir / "hidden.ply",
                         "PLY header word 'myvertex_indexes' (vtkPLY rewrites it)");
    write_text(dir / "empty.ply", vertex + "element face 0\n" + data);
    BCID_EXPECT_IO_ERROR(read_surface(dir / "empty.ply"), dir / "empty.ply",
                         "PLY element 'face' has no properties");
    write_text(dir / "other.ply", vertex + "element edge 1\nproperty int a\n" + face + data);
    BCID_EXPECT_IO_ERROR(read_surface(dir / "other.ply"), dir / "other.ply",
                         "PLY element 'edge' (bcid reads the vertex and face elements only)");
    write_text(dir / "word.ply", vertex + face + "end_header\n0 0 0\n1 vertex_index 0\n0 1 0\n3 0 1 2\n");
    BCID_EXPECT_IO_ERROR(read_surface(dir / "word.ply"), dir / "word.ply",
                         "PLY data line 2: 'vertex_index' is not a number");
    write_text(dir / "end.ply", vertex + face + "end_headers\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    BCID_EXPECT_IO_ERROR(read_surface(dir / "end.ply"), dir / "end.ply",
                         "the PLY header's last line is not 'end_header'");
    write_text(dir / "end_cr.ply", vertex + face + "end_header \r\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    EXPECT_EQ(read_surface(dir / "end_cr.ply").num_faces(), 1);
    write_text(dir / "unended.ply", vertex + face + "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2");
    BCID_EXPECT_IO_ERROR(read_surface(dir / "unended.ply"), dir / "unended.ply",
                         "PLY data line 4 does not end with a newline");
    write_text(dir / "twice.ply", vertex + face + face + data);
    BCID_EXPECT_IO_ERROR(read_surface(dir / "twice.ply"), dir / "twice.ply",
                         "PLY element 'face' is declared twice");
}

}  // namespace
}  // namespace bcid::mesh::io::test
