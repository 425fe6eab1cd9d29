// Tests of check_xml_counts (through read_mesh): declared counts and compressed block headers of
// VTK XML files are checked before VTK allocates what they say.
#include <bcid/mesh/io/read_mesh.hpp>
#include <bcid/mesh/io/read_surface.hpp>
#include <bcid/mesh/io/write_mesh.hpp>
#include <bcid/mesh/io/write_surface.hpp>

#include "io_test_support.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <array>
#include <cstdint>
#include <cstring>

#include <vtkCellArray.h>
#include <vtkCellType.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkUnsignedCharArray.h>
#include <vtkPolyData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>

namespace bcid::mesh::io::test {
namespace {

std::string tet_vtu(const std::string& piece_attributes) {
    return "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\"><UnstructuredGrid><Piece " +
           piece_attributes +
           "><Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">"
           "0 0 0 1 0 0 0 1 0 0 0 1</DataArray></Points><Cells>"
           "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 2 3</DataArray>"
           "<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">4</DataArray>"
           "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">10</DataArray>"
           "</Cells></Piece></UnstructuredGrid></VTKFile>\n";
}

TEST(XmlVtkCheck, XmlCountsMustBeCountsWithinTheLimitsAndTheFile) {
    TempDir dir;
    write_text(dir / "tet.vtu", tet_vtu("NumberOfPoints=\"4\" NumberOfCells=\"1\""));
    EXPECT_EQ(read_mesh(dir / "tet.vtu").num_tets(), 1);
    write_text(dir / "huge.vtu", tet_vtu("NumberOfPoints=\"4\" NumberOfCells=\"100000000\""));
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "huge.vtu"), dir / "huge.vtu", "more than bcid reads");
    write_text(dir / "room.vtu", tet_vtu("NumberOfPoints=\"4000\" NumberOfCells=\"1\""));
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "room.vtu"), dir / "room.vtu", "can hold");
    write_text(dir / "text.vtu", tet_vtu("NumberOfPoints=\"four\" NumberOfCells=\"1\""));
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "text.vtu"), dir / "text.vtu", "is not a count");
    write_text(dir / "negative.vtu", tet_vtu("NumberOfPoints=\"-4\" NumberOfCells=\"1\""));
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "negative.vtu"), dir / "negative.vtu", "is not a count");
}

TEST(XmlVtkCheck, XmlCellListsAreCheckedBeforeUse) {
    TempDir dir;
    std::string text = tet_vtu("NumberOfPoints=\"4\" NumberOfCells=\"1\"");
    text.replace(text.find(">4</DataArray>"), 14, ">40</DataArray>");
    write_text(dir / "offsets.vtu", text);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "offsets.vtu"), dir / "offsets.vtu", "offset");
}

// The fuzzer's finding: a zlib block header declaring a 256 GiB block (VTK allocated it).
TEST(XmlVtkCheck, RefusesACompressedBlockLargerThanTheFileCanHold) {
    const fs::path path = fs::path(config::kTestDataDir) / "fuzz_findings" /
                          "mesh_vtu-zlib-block-size.vtu";
    BCID_EXPECT_IO_ERROR(read_mesh(path), path, "compressed data array declares");
    // And one whose compressed size is past the file (VTK allocated that).
    const fs::path sizes = fs::path(config::kTestDataDir) / "fuzz_findings" /
                           "mesh_vtu-zlib-compressed-size.vtu";
    BCID_EXPECT_IO_ERROR(read_mesh(sizes), sizes, "compressed block 0");
    const fs::path format = fs::path(config::kTestDataDir) / "fuzz_findings" /
                            "mesh_vtu-unknown-format.vtu";
    BCID_EXPECT_IO_ERROR(read_mesh(format), format, "format \"eppended\"");
    // Blocks of 0 bytes: VTK divided by the block size (SIGFPE).
    const fs::path zero = fs::path(config::kTestDataDir) / "fuzz_findings" /
                          "mesh_vtu-zlib-zero-block-size.vtu";
    BCID_EXPECT_IO_ERROR(read_mesh(zero), zero, "blocks of 0 bytes");
    TempDir dir;
    write_mesh(dir / "grid.vtu", grid_mesh(2, 0.01));  // appended, compressed: passes
    EXPECT_EQ(read_mesh(dir / "grid.vtu").num_tets(), 48);
}

// A fuzz finding: appended data that does not start with '_' (VTK takes whatever character is
// there for it, so every offset shifts and VTK sized a block table from the bytes it then read).
TEST(XmlVtkCheck, AppendedDataStartsWithAnUnderscore) {
    const fs::path path = fs::path(config::kTestDataDir) / "fuzz_findings" /
                          "mesh_vtu-appended-without-underscore.vtu";
    BCID_EXPECT_IO_ERROR(read_mesh(path), path, "the appended data does not start with '_'");
    TempDir dir;
    write_mesh(dir / "grid.vtu", grid_mesh(1, 0.01));
    std::string bytes = read_text(dir / "grid.vtu");
    const size_t underscore = bytes.find('_', bytes.find("<AppendedData"));
    ASSERT_NE(underscore, std::string::npos);
    bytes[underscore] = 'U';
    write_text(dir / "shifted.vtu", bytes);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "shifted.vtu"), dir / "shifted.vtu", "does not start with '_'");
    // VTK reads an array with an offset as appended, whatever its format (a fuzz finding: a
    // block table sized from the bytes there).
    const fs::path offset =
        fs::path(config::kTestDataDir) / "fuzz_findings" / "mesh_vtu-offset-without-format.vtu";
    BCID_EXPECT_IO_ERROR(read_mesh(offset), offset, "a data array of format \"ascii\" has an offset");
    std::string no_offset = read_text(dir / "grid.vtu");
    const size_t first = no_offset.find(" offset=\"");
    ASSERT_NE(first, std::string::npos);
    no_offset.replace(first, 8, " offsex=");
    write_text(dir / "no_offset.vtu", no_offset);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "no_offset.vtu"), dir / "no_offset.vtu",
                         "of format \"appended\" has no offset");
}

// Base64 text holds base64 only: a NUL in appended data (VTK read its block table from other
// bytes than the check: the surface_vtp fuzz finding of 2026-12-20) or a stray byte in a binary
// DataArray is named.
TEST(XmlVtkCheck, Base64DataHoldsBase64Only) {
    const fs::path finding = fs::path(config::kTestDataDir) / "fuzz_findings" / "surface_vtp-nul-in-base64.vtp";
    BCID_EXPECT_IO_ERROR(read_surface(finding), finding, "the appended base64 data holds a byte that is not base64 (0x00");
    TempDir dir;
    write_mesh(dir / "grid.vtu", grid_mesh(1, 0.01));
    vtkNew<vtkXMLUnstructuredGridReader> reader;
    reader->SetFileName((dir / "grid.vtu").c_str());
    reader->Update();
    vtkNew<vtkXMLUnstructuredGridWriter> writer;
    writer->SetDataMode(vtkXMLWriter::Binary);
    writer->SetInputData(reader->GetOutput());
    writer->SetFileName((dir / "binary.vtu").c_str());
    ASSERT_EQ(writer->Write(), 1);
    EXPECT_EQ(read_mesh(dir / "binary.vtu").num_tets(), 6);
    std::string bytes = read_text(dir / "binary.vtu");
    const size_t array = bytes.find("format=\"binary\"");
    ASSERT_NE(array, std::string::npos);
    const size_t content = bytes.find_first_not_of(" \n\t", bytes.find('>', array) + 1);
    bytes[content + 2] = '!';
    write_text(dir / "stray.vtu", bytes);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "stray.vtu"), dir / "stray.vtu", "a binary DataArray holds a byte that is not base64 (0x21");
}

// The surface_vtu fuzz finding of 2026-12-23: a '=' second in a base64 group ("x=eJ") decodes as
// 0 for VTK and the group still yields three bytes, the last of a block's compressed size: 3.3 GB,
// which VTK allocated; the check had stopped decoding at the '=' and taken the header as short.
TEST(XmlVtkCheck, Base64IsDecodedAsVtkDecodesIt) {
    const fs::path finding =
        fs::path(config::kTestDataDir) / "fuzz_findings" / "surface_vtu-equals-inside-base64-group.vtu";
    BCID_EXPECT_IO_ERROR(read_surface(finding), finding,
                         "compressed block 0 of a data array declares 3288334366 bytes");
    BCID_EXPECT_IO_ERROR(read_mesh(finding), finding, "compressed block 0 of a data array declares 3288334366 bytes");
}

// A compressed array must hold the bytes of the values its piece declares (VTK reads the blocks
// that hold them, past its block table when there are too few).
TEST(XmlVtkCheck, CompressedArraysHoldTheirDeclaredValues) {
    const fs::path finding = fs::path(config::kTestDataDir) / "fuzz_findings" / "surface_vtp-points-without-blocks.vtp";
    BCID_EXPECT_IO_ERROR(read_surface(finding), finding, "a compressed data array holds 0 bytes, its declared values need 36");
    TempDir dir;
    write_mesh(dir / "grid.vtu", grid_mesh(1, 0.01));
    std::string bytes = read_text(dir / "grid.vtu");
    const size_t piece = bytes.find("NumberOfPoints=\"");
    ASSERT_NE(piece, std::string::npos);
    const size_t value = piece + std::string("NumberOfPoints=\"").size();
    const size_t end = bytes.find('"', value);
    const int points = std::stoi(bytes.substr(value, end - value));
    bytes.replace(value, end - value, std::to_string(points + 1000));
    write_text(dir / "more.vtu", bytes);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "more.vtu"), dir / "more.vtu", "its declared values need");
}

// A zlib block that does not inflate (VTK dereferenced null: the surface_vtp fuzz finding) or
// inflates to another size than its header says is refused; files VTK wrote pass.
TEST(XmlVtkCheck, CompressedBlocksMustInflateToTheirSize) {
    TempDir dir;
    write_mesh(dir / "grid.vtu", grid_mesh(2, 0.01));
    const std::string bytes = read_text(dir / "grid.vtu");
    const size_t data = bytes.find('_', bytes.find("<AppendedData"));
    // The first block's zlib header: 0x78 and a check byte that depends on the level (bcid
    // writes level 1, 0x01; VTK's default is 0x9c).
    size_t stream = std::string::npos;
    for (size_t k = bytes.find('x', data); k != std::string::npos && k + 1 < bytes.size(); k = bytes.find('x', k + 1))
        if ((0x78 * 256 + static_cast<unsigned char>(bytes[k + 1])) % 31 == 0) {
            stream = k;
            break;
        }
    ASSERT_NE(stream, std::string::npos);
    std::string corrupt = bytes;
    const fs::path last = fs::path(config::kTestDataDir) / "fuzz_findings" /
                          "mesh_vtu-last-block-longer.vtu";
    BCID_EXPECT_IO_ERROR(read_mesh(last), last, "last block (192 bytes) is longer than its blocks (128 bytes)");
    for (size_t k = stream + 2; k < stream + 8; ++k) corrupt[k] = static_cast<char>(0xff);
    write_text(dir / "corrupt.vtu", corrupt);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "corrupt.vtu"), dir / "corrupt.vtu",
                         "compressed block 0 of a data array does not inflate");
    // The same with VTK's LZ4 and LZMA compressors: the first array's first block, after its
    // header of 3 + blocks words (raw appended data, 64-bit words).
    vtkNew<vtkXMLUnstructuredGridReader> reader;
    reader->SetFileName((dir / "grid.vtu").c_str());
    reader->Update();
    for (const int compressor : {vtkXMLWriter::LZ4, vtkXMLWriter::LZMA}) {
        const fs::path path = dir / fmt::format("c{}.vtu", compressor);
        vtkNew<vtkXMLUnstructuredGridWriter> writer;
        writer->SetDataModeToAppended();
        writer->SetEncodeAppendedData(false);
        writer->SetHeaderTypeToUInt64();
        writer->SetCompressorType(compressor);
        writer->SetInputData(reader->GetOutput());
        writer->SetFileName(path.c_str());
        ASSERT_EQ(writer->Write(), 1);
        ASSERT_EQ(read_mesh(path).num_tets(), 48);
        std::string written = read_text(path);
        const size_t start = written.find('_', written.find("<AppendedData")) + 1;
        std::uint64_t blocks = 0;
        std::memcpy(&blocks, written.data() + start, sizeof blocks);
        const size_t first_block = start + 8 * (3 + blocks);
        ASSERT_LT(first_block + 8, written.size());
        for (size_t k = first_block; k < first_block + 8; ++k) written[k] = static_cast<char>(0xff);
        write_text(path, written);
        BCID_EXPECT_IO_ERROR(read_mesh(path), path, "compressed block 0 of a data array does not inflate");
    }
}

// The mesh_vtu fuzz finding of CI on 2026-12-23: VTK sizes the connectivity it reads by the last
// cell offset, here 7.7e16 read from raw appended data (an allocation of 620 PB); refused before
// VTK reads, in every encoding VTK writes and in ASCII.
TEST(XmlVtkCheck, OffsetsCannotDeclareMoreConnectivityThanTheFileHolds) {
    const fs::path finding = fs::path(config::kTestDataDir) / "fuzz_findings" / "mesh_vtu-last-offset-huge.vtu";
    BCID_EXPECT_IO_ERROR(read_mesh(finding), finding, "an offsets array ends at 7.742659124075366e+16");
    TempDir dir;
    std::string ascii = tet_vtu("NumberOfPoints=\"4\" NumberOfCells=\"1\"");
    ascii.replace(ascii.find(">4</DataArray>"), 14, ">40000000000000</DataArray>");
    write_text(dir / "ascii.vtu", ascii);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "ascii.vtu"), dir / "ascii.vtu", "an offsets array ends at 40000000000000");
    // Point data may be named "offsets" and hold anything: not a cell list, not checked.
    std::string field = tet_vtu("NumberOfPoints=\"4\" NumberOfCells=\"1\"");
    field.replace(field.find("<Points>"), 8,
                  "<PointData><DataArray type=\"Float64\" Name=\"offsets\" format=\"ascii\">1e30 2 3 4</DataArray>"
                  "</PointData><Points>");
    write_text(dir / "field.vtu", field);
    EXPECT_EQ(read_mesh(dir / "field.vtu").num_tets(), 1);
    // A grid whose one tetrahedron's offset is 2^40, in each encoding VTK writes.
    vtkNew<vtkPoints> points;
    for (const auto& p : {std::array{0., 0., 0.}, {1., 0., 0.}, {0., 1., 0.}, {0., 0., 1.}}) points->InsertNextPoint(p.data());
    vtkNew<vtkIdTypeArray> offsets, connectivity;
    for (const vtkIdType v : {vtkIdType{0}, vtkIdType{1} << 40}) offsets->InsertNextValue(v);
    for (const vtkIdType v : {0, 1, 2, 3}) connectivity->InsertNextValue(v);
    vtkNew<vtkCellArray> cells;
    cells->SetData(offsets, connectivity);
    vtkNew<vtkUnsignedCharArray> types;
    types->InsertNextValue(VTK_TETRA);
    vtkNew<vtkUnstructuredGrid> grid;
    grid->SetPoints(points);
    grid->SetCells(types, cells);
    int written = 0;
    for (const int mode : {vtkXMLWriter::Binary, vtkXMLWriter::Appended})
        for (const bool base64 : {false, true})
            for (const bool zlib : {false, true})
                for (const int header : {vtkXMLWriter::UInt32, vtkXMLWriter::UInt64}) {
                    if (mode != vtkXMLWriter::Appended && base64) continue;
                    const std::string name = fmt::format("m{}_b{}_z{}_h{}.vtu", mode, base64, zlib, header);
                    vtkNew<vtkXMLUnstructuredGridWriter> writer;
                    writer->SetDataMode(mode);
                    writer->SetEncodeAppendedData(base64);
                    writer->SetHeaderType(header);
                    if (zlib) writer->SetCompressorTypeToZLib();
                    else writer->SetCompressorTypeToNone();
                    writer->SetInputData(grid);
                    writer->SetFileName((dir / name).c_str());
                    ASSERT_EQ(writer->Write(), 1) << name;
                    BCID_EXPECT_IO_ERROR(read_mesh(dir / name), dir / name, "an offsets array ends at 1099511627776");
                    ++written;
                }
    EXPECT_EQ(written, 12);
}

// A single tetrahedron in raw appended data (64-bit headers, no compressor): its one offset and
// the byte count its offsets array's header declares.
std::string raw_tet(std::int64_t offset, std::uint64_t offsets_header = 8) {
    const auto word = [](std::uint64_t v) { return std::string(reinterpret_cast<const char*>(&v), 8); };
    std::string points;
    for (const double c : {0., 0., 0., 1., 0., 0., 0., 1., 0., 0., 0., 1.}) points += std::string(reinterpret_cast<const char*>(&c), 8);
    std::string connectivity;
    for (const std::int64_t v : {0, 1, 2, 3}) connectivity += std::string(reinterpret_cast<const char*>(&v), 8);
    const std::string blobs[] = {word(points.size()) + points, word(connectivity.size()) + connectivity,
                                 word(offsets_header) + std::string(reinterpret_cast<const char*>(&offset), 8),
                                 word(1) + std::string(1, static_cast<char>(10))};
    size_t at[4] = {0, 0, 0, 0};
    for (int k = 1; k < 4; ++k) at[k] = at[k - 1] + blobs[k - 1].size();
    return fmt::format(
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
        "<UnstructuredGrid><Piece NumberOfPoints=\"4\" NumberOfCells=\"1\">\n"
        "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"appended\" offset=\"{}\"/></Points>\n"
        "<Cells><DataArray type=\"Int64\" Name=\"connectivity\" format=\"appended\" offset=\"{}\"/>\n"
        "<DataArray type=\"Int64\" Name=\"offsets\" format=\"appended\" offset=\"{}\"/>\n"
        "<DataArray type=\"UInt8\" Name=\"types\" format=\"appended\" offset=\"{}\"/></Cells>\n"
        "</Piece></UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_{}{}{}{}\n</AppendedData>\n</VTKFile>\n",
        at[0], at[1], at[2], at[3], blobs[0], blobs[1], blobs[2], blobs[3]);
}

// After a review of the offsets check (2026-12-23): what VTK reads and the check must read too.
TEST(XmlVtkCheck, TheCheckReadsWhatVtkReads) {
    TempDir dir;
    write_text(dir / "tet.vtu", raw_tet(4));
    EXPECT_EQ(read_mesh(dir / "tet.vtu").num_tets(), 1);
    // VTK accepts a short uncompressed read and leaves the rest of its buffer as it was.
    write_text(dir / "short.vtu", raw_tet(4, 0));
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "short.vtu"), dir / "short.vtu", "an offsets array holds 0 bytes");
    // ASCII values as VTK's stream reads them: with a sign, and a negative value of an unsigned
    // type (modulo 2^64).
    const std::string ascii = tet_vtu("NumberOfPoints=\"4\" NumberOfCells=\"1\"");
    const std::pair<const char*, const char*> odd[] = {{">+90000000000000", "Int32"}, {">-1", "UInt64"}};
    int k = 0;
    for (const auto& [values, type] : odd) {
        std::string text = ascii;
        text.replace(text.find(">4</DataArray>"), 2, values);
        const size_t name = text.find("Name=\"offsets\"");
        text.replace(text.rfind("Int32", name), 5, type);
        const fs::path path = dir / fmt::format("ascii{}.vtu", k++);
        write_text(path, text);
        BCID_EXPECT_IO_ERROR(read_mesh(path), path, "an offsets array ends at");
    }
    // Markup the check cannot follow as expat does is refused; comments outside the values are
    // skipped (meshio writes one), inside them refused (VTK reads the raw bytes there).
    const std::pair<std::string, const char*> markup[] = {
        {"<!DOCTYPE VTKFile [<!ENTITY o \"offsets\">]>", "document type"},
        {"<![CDATA[x]]>", "CDATA"},
    };
    for (const auto& [text, message] : markup) {
        const fs::path path = dir / "markup.vtu";
        write_text(path, text + ascii);
        BCID_EXPECT_IO_ERROR(read_mesh(path), path, message);
    }
    std::string quoted = ascii;
    quoted.replace(quoted.find("<DataArray type=\"Int32\" Name=\"offsets\""), 10, "<DataArray a=\">\"");
    write_text(dir / "quoted.vtu", quoted);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "quoted.vtu"), dir / "quoted.vtu", "'>' inside an attribute value");
    std::string apostrophe = ascii;  // a value holding the other quote passes
    apostrophe.replace(apostrophe.find("<DataArray type=\"Int32\" Name=\"offsets\""), 10, "<DataArray a=\"it's\"");
    write_text(dir / "apostrophe.vtu", apostrophe);
    EXPECT_EQ(read_mesh(dir / "apostrophe.vtu").num_tets(), 1);
    std::string referenced = ascii;
    referenced.replace(referenced.find("Name=\"offsets\""), 15, "Name=\"&#111;ffsets\"");
    write_text(dir / "referenced.vtu", referenced);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "referenced.vtu"), dir / "referenced.vtu", "character reference");
    write_text(dir / "commented.vtu", "<!-- made by hand -->\n" + ascii);
    EXPECT_EQ(read_mesh(dir / "commented.vtu").num_tets(), 1);
    std::string inside = ascii;
    inside.replace(inside.find(">4</DataArray>"), 2, "><!-- 4 -->4");
    write_text(dir / "inside.vtu", inside);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "inside.vtu"), dir / "inside.vtu", "a comment inside a data array");
    // A compressor VTK does not know (it reads the data as uncompressed then).
    write_mesh(dir / "grid.vtu", grid_mesh(1, 0.01));
    std::string other = read_text(dir / "grid.vtu");
    other.replace(other.find("vtkZLibDataCompressor"), 21, "vtkFooDataCompressor");
    write_text(dir / "other.vtu", other);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "other.vtu"), dir / "other.vtu", "compressor \"vtkFooDataCompressor\" is none VTK reads");
    // A block table past the file's end (VTK reads only the blocks it needs).
    vtkNew<vtkXMLUnstructuredGridReader> reader;
    reader->SetFileName((dir / "grid.vtu").c_str());
    reader->Update();
    vtkNew<vtkXMLUnstructuredGridWriter> writer;
    writer->SetDataModeToAppended();
    writer->SetEncodeAppendedData(false);
    writer->SetHeaderTypeToUInt64();
    writer->SetCompressorTypeToZLib();
    writer->SetBlockSize(64);
    writer->SetInputData(reader->GetOutput());
    writer->SetFileName((dir / "blocks.vtu").c_str());
    ASSERT_EQ(writer->Write(), 1);
    ASSERT_EQ(read_mesh(dir / "blocks.vtu").num_tets(), 6);
    std::string blocks = read_text(dir / "blocks.vtu");
    const size_t start = blocks.find('_', blocks.find("<AppendedData")) + 1;
    std::uint64_t count = 0;
    std::memcpy(&count, blocks.data() + start, 8);
    ASSERT_GE(count, 2u);
    const std::uint64_t past = blocks.size();
    std::memcpy(blocks.data() + start + 8 * 4, &past, 8);  // the second block's compressed size
    write_text(dir / "past.vtu", blocks);
    BCID_EXPECT_IO_ERROR(read_mesh(dir / "past.vtu"), dir / "past.vtu", "the compressed blocks of a data array declare");
}

// Every encoding VTK's own writers produce passes the checks: ASCII, inline base64, appended
// raw and base64, uncompressed and with each compressor (zlib, LZ4, LZMA), blocks of 64 bytes (many per array), 32- and 64-bit
// headers.
TEST(XmlVtkCheck, PassesEveryEncodingVtkWrites) {
    TempDir dir;
    write_mesh(dir / "grid.vtu", grid_mesh(2, 0.01));
    write_surface(dir / "octahedron.vtp", octahedron());
    vtkNew<vtkXMLUnstructuredGridReader> grid;
    grid->SetFileName((dir / "grid.vtu").c_str());
    grid->Update();
    vtkNew<vtkXMLPolyDataReader> surface;
    surface->SetFileName((dir / "octahedron.vtp").c_str());
    surface->Update();
    int written = 0;
    for (const int mode : {vtkXMLWriter::Ascii, vtkXMLWriter::Binary, vtkXMLWriter::Appended})
        for (const bool base64 : {false, true})
            for (const int compressor : {vtkXMLWriter::NONE, vtkXMLWriter::ZLIB, vtkXMLWriter::LZ4, vtkXMLWriter::LZMA})
                for (const int header : {vtkXMLWriter::UInt32, vtkXMLWriter::UInt64}) {
                    if (mode != vtkXMLWriter::Appended && base64) continue;
                    const std::string name = fmt::format("m{}_b{}_c{}_h{}", mode, base64, compressor, header);
                    const auto configure = [&](vtkXMLWriter* writer) {
                        writer->SetDataMode(mode);
                        writer->SetEncodeAppendedData(base64);
                        writer->SetHeaderType(header);
                        writer->SetBlockSize(64);
                        writer->SetCompressorType(compressor);
                    };
                    vtkNew<vtkXMLUnstructuredGridWriter> mesh_writer;
                    configure(mesh_writer);
                    mesh_writer->SetInputData(grid->GetOutput());
                    mesh_writer->SetFileName((dir / (name + ".vtu")).c_str());
                    ASSERT_EQ(mesh_writer->Write(), 1) << name;
                    EXPECT_EQ(read_mesh(dir / (name + ".vtu")).num_tets(), 48) << name;
                    vtkNew<vtkXMLPolyDataWriter> surface_writer;
                    configure(surface_writer);
                    surface_writer->SetInputData(surface->GetOutput());
                    surface_writer->SetFileName((dir / (name + ".vtp")).c_str());
                    ASSERT_EQ(surface_writer->Write(), 1) << name;
                    EXPECT_EQ(read_surface(dir / (name + ".vtp")).num_faces(), 8) << name;
                    ++written;
                }
    EXPECT_EQ(written, 32);
}

}  // namespace
}  // namespace bcid::mesh::io::test
