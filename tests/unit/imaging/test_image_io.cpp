// Tests of image_io: round trips of every format with oblique geometry, NIfTI's RAS read as LPS,
// labels, atomic writes and errors naming the file.
#include <bcid/core/error.hpp>
#include <bcid/imaging/image_io.hpp>
#include <bcid/source_tree.hpp>

#include "imaging_test_support.hpp"
#include "support/scoped_env.hpp"

#include <bcid/imaging/itk_loader.hpp>

#include <gtest/gtest.h>

#include <array>

#include <cstring>
#include <optional>
#include <string>
#include <vector>
#include <fstream>

namespace bcid::imaging::test {
namespace {

Image3 oblique_image() {
    return image_of({7, 5, 4}, Vec3(0.012, -0.034, 0.056), Vec3(0.0008, 0.001, 0.0012),
                    rotation(30.0, Vec3(1, 2, 3)),
                    [](const Vec3& x) { return static_cast<float>(1e3 * x.x() + 1e4 * x.y() * x.z()); });
}

class ImageFormat : public ::testing::TestWithParam<const char*> {};

TEST_P(ImageFormat, RoundTripKeepsValuesAndGeometry) {
    TempDir dir;
    const Image3 image = oblique_image();
    const fs::path path = dir / (std::string("image") + GetParam());
    write_image(path, image, PixelKind::Intensity);
    const Image3 back = read_image(path);
    EXPECT_EQ(back.size, image.size);
    // NIfTI stores its geometry in single precision (mm): 1e-8 m is its rounding at 60 mm.
    EXPECT_LE((back.origin - image.origin).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_LE((back.spacing - image.spacing).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LE((back.direction - image.direction).cwiseAbs().maxCoeff(), 1e-6);
    ASSERT_EQ(back.values.size(), image.values.size());
    for (std::size_t v = 0; v < image.values.size(); ++v) ASSERT_EQ(back.values[v], image.values[v]) << v;
}

INSTANTIATE_TEST_SUITE_P(ImageIo, ImageFormat, ::testing::Values(".nii", ".nii.gz", ".nrrd", ".mha"),
                         [](const auto& test_info) {
                             std::string name = test_info.param + 1;
                             for (char& c : name)
                                 if (c == '.') c = '_';
                             return name;
                         });

TEST(ItkModule, IsFoundInTheBuildTreeAndAMissingOneIsAClearError) {
    {
        const bcid::test::ScopedEnv env("BCID_ITK_MODULE", std::nullopt);
        const detail::ItkModule module = detail::load_itk_module();
        EXPECT_EQ(module.path.filename(), "libbcid_itk.so");
        EXPECT_EQ(module.path.parent_path().filename(), "bcid");
        EXPECT_NE(module.read, nullptr);
        EXPECT_NE(module.write, nullptr);
    }
    const TempDir dir;
    const bcid::test::ScopedEnv env("BCID_ITK_MODULE", (dir / "libbcid_itk.so").string());
    EXPECT_EQ(detail::itk_module_candidates(), std::vector<fs::path>{dir / "libbcid_itk.so"});
    std::string message;
    try {
        detail::load_itk_module();
    } catch (const Error& e) {
        message = e.what();
    }
    EXPECT_NE(message.find("bcid was built with image I/O (ITK) support but the module libbcid_itk.so "
                           "was not found (looked in " + (dir / "libbcid_itk.so").string() +
                           "); set BCID_ITK_MODULE to its path"),
              std::string::npos)
        << message;
}

TEST(ImageIo, LabelsAreWrittenAsIntegers) {
    TempDir dir;
    Image3 labels = oblique_image();
    for (float& v : labels.values) v = std::round(v / 10.0f);
    write_image(dir / "labels.nii.gz", labels, PixelKind::Label);
    const Image3 back = read_image(dir / "labels.nii.gz");
    EXPECT_EQ(back.values, labels.values);
    labels.values[2] = 1e6f;
    const std::string m = error_of([&] { write_image(dir / "big.nrrd", labels, PixelKind::Label); });
    EXPECT_NE(m.find("big.nrrd"), std::string::npos) << m;
    EXPECT_NE(m.find("16-bit"), std::string::npos) << m;
    EXPECT_FALSE(fs::exists(dir / "big.nrrd"));
}

// The bytes of a NIfTI-1 file of 2 x 2 x 2 voxels of `datatype` (`bitpix` bits each), spacing
// `pixdim` (mm), voxels from `vox_offset`, qform_code 1 (scanner), the voxels left at zero.
std::vector<char> nifti_bytes(std::int16_t datatype, std::int16_t bitpix, const std::array<float, 3>& pixdim,
                              float vox_offset) {
    std::vector<char> bytes(static_cast<std::size_t>(vox_offset) + 8 * static_cast<std::size_t>(bitpix / 8), 0);
    const auto put = [&](std::size_t at, auto value) { std::memcpy(&bytes[at], &value, sizeof value); };
    put(0, std::int32_t{348});
    const std::int16_t dims[8] = {3, 2, 2, 2, 1, 1, 1, 1};
    std::memcpy(&bytes[40], dims, sizeof dims);
    put(70, datatype);
    put(72, bitpix);
    const float pixdims[8] = {1, pixdim[0], pixdim[1], pixdim[2], 1, 1, 1, 1};
    std::memcpy(&bytes[76], pixdims, sizeof pixdims);
    put(108, vox_offset);
    put(252, std::int16_t{1});  // qform_code: scanner
    std::memcpy(&bytes[344], "n+1\0", 4);
    return bytes;
}

// A NIfTI-1 file written byte by byte: qform RAS origin (10, 20, 30) mm, identity rotation,
// 2 x 2 x 2 float voxels of 1, 2 and 3 mm. ITK, hence bcid, reads it in LPS: x and y negated.
TEST(ImageIo, NiftiRasIsReadAsLps) {
    TempDir dir;
    std::vector<char> bytes = nifti_bytes(16, 32, {1, 2, 3}, 352.0f);  // float32
    auto put = [&](std::size_t at, auto value) { std::memcpy(&bytes[at], &value, sizeof value); };
    put(268, 10.0f);
    put(272, 20.0f);
    put(276, 30.0f);
    for (int v = 0; v < 8; ++v) put(352 + 4 * v, static_cast<float>(v));
    {
        std::ofstream out(dir / "ras.nii", std::ios::binary);
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    }
    const Image3 image = read_image(dir / "ras.nii");
    EXPECT_LE((image.origin - Vec3(-0.010, -0.020, 0.030)).norm(), 1e-12);
    EXPECT_LE((image.direction - Vec3(-1, -1, 1).asDiagonal().toDenseMatrix()).norm(), 1e-12);
    EXPECT_LE((image.spacing - Vec3(0.001, 0.002, 0.003)).norm(), 1e-12);
    EXPECT_EQ(image.values[5], 5.0f);
}

// A NIfTI-1 file of 2 x 2 x 2 int16 voxels v (0..7) with scl_slope and scl_inter, its voxels
// from vox_offset (an extension of zeros between the header and them), cut to `size` bytes when
// that is positive.
void write_scaled_nifti(const fs::path& path, float slope, float intercept, float vox_offset, std::size_t size = 0) {
    std::vector<char> bytes = nifti_bytes(4, 16, {1, 1, 1}, vox_offset);  // int16
    auto put = [&](std::size_t at, auto value) { std::memcpy(&bytes[at], &value, sizeof value); };
    put(112, slope);
    put(116, intercept);
    if (vox_offset > 352.0f) bytes[348] = 1;  // an extension follows
    for (int v = 0; v < 8; ++v) put(static_cast<std::size_t>(vox_offset) + 2 * static_cast<std::size_t>(v), static_cast<std::int16_t>(v));
    if (size > 0) bytes.resize(size);
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// CT as scanners write it: int16 on disk with an intercept of -1024 (and a slope). The voxels
// are read scaled, and the size check counts the stored int16, not the float voxels ITK makes of
// them (such files were refused as truncated). Voxels after an extension are found at vox_offset,
// and a file cut short there, or whose vox_offset lies past its end, is refused (both were read
// without an error, the first with its last voxels missing, the second as all zeros).
TEST(ImageIo, ScaledNiftiAndVoxelOffsets) {
    TempDir dir;
    write_scaled_nifti(dir / "ct.nii", 2.0f, -1024.0f, 352.0f);
    const Image3 ct = read_image(dir / "ct.nii");
    ASSERT_EQ(ct.values.size(), 8u);
    for (int v = 0; v < 8; ++v) EXPECT_EQ(ct.values[static_cast<std::size_t>(v)], 2.0f * static_cast<float>(v) - 1024.0f) << v;
    write_scaled_nifti(dir / "extension.nii", 1.0f, 0.0f, 1024.0f);
    const Image3 extension = read_image(dir / "extension.nii");
    ASSERT_EQ(extension.values.size(), 8u);
    EXPECT_EQ(extension.values[7], 7.0f);
    const auto expect = [](const fs::path& path, const std::string& fragment) {
        const std::string m = error_of([&] { (void)read_image(path); });
        EXPECT_NE(m.find(path.filename().string()), std::string::npos) << m;
        EXPECT_NE(m.find(fragment), std::string::npos) << m;
    };
    write_scaled_nifti(dir / "extension_cut.nii", 1.0f, 0.0f, 1024.0f, 1024 + 10);
    expect(dir / "extension_cut.nii", "declares 16 bytes of voxels from byte 1024, the file holds 10 after it");
    write_scaled_nifti(dir / "offset_beyond.nii", 1.0f, 0.0f, 1024.0f, 600);
    expect(dir / "offset_beyond.nii", "declares 16 bytes of voxels from byte 1024, the file holds 0 after it");
}

// A vector image reads as its first component (README, File formats): ITK's scalar reader
// made the product of two components and the luminance of three.
TEST(ImageIo, VectorImagesReadTheirFirstComponent) {
    TempDir dir;
    for (const int components : {2, 3}) {
        const fs::path path = dir / ("vector" + std::to_string(components) + ".nrrd");
        {
            std::ofstream out(path, std::ios::binary);
            out << "NRRD0004\ntype: float\ndimension: 4\nsizes: " << components
                << " 2 2 2\nkinds: vector domain domain domain\nspace: left-posterior-superior\n"
                   "space directions: none (1,0,0) (0,1,0) (0,0,1)\nspace origin: (0,0,0)\nendian: little\n"
                   "encoding: raw\n\n";
            for (int v = 0; v < 8; ++v)
                for (int c = 0; c < components; ++c) {
                    const float value = static_cast<float>(v + 1) * static_cast<float>(c + 1) * (c == 0 ? 1.0f : 10.0f);
                    out.write(reinterpret_cast<const char*>(&value), sizeof value);
                }
        }
        const Image3 image = read_image(path);
        ASSERT_EQ(image.values.size(), 8u) << components;
        for (int v = 0; v < 8; ++v) EXPECT_EQ(image.values[static_cast<std::size_t>(v)], static_cast<float>(v + 1)) << components;
    }
}

// Voxels in a data file beside the header: a .mhd with a short .raw gave half an organ and an
// .nhdr the same, without an error (MetaIO and NrrdIO read short files silently); a .nrrd whose
// header names a data file was refused as a truncated attached file.
TEST(ImageIo, DetachedDataFilesAreChecked) {
    TempDir dir;
    const auto raw = [&](const std::string& file, int floats) {
        std::ofstream out(dir / file, std::ios::binary);
        for (int v = 0; v < floats; ++v) {
            const float value = static_cast<float>(v);
            out.write(reinterpret_cast<const char*>(&value), sizeof value);
        }
    };
    const std::string nrrd = "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nspace: left-posterior-superior\n"
                             "space directions: (1,0,0) (0,1,0) (0,0,1)\nspace origin: (0,0,0)\nendian: little\n"
                             "encoding: raw\n";
    const std::string meta = "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_FLOAT\n"
                             "BinaryData = True\nBinaryDataByteOrderMSB = False\n";
    raw("full.raw", 8);
    raw("short.raw", 5);
    std::ofstream(dir / "full.nrrd") << nrrd << "data file: full.raw\n\n";
    std::ofstream(dir / "full.nhdr") << nrrd << "data file: full.raw\n";
    std::ofstream(dir / "short.nhdr") << nrrd << "data file: short.raw\n";
    std::ofstream(dir / "full.mhd") << meta << "ElementDataFile = full.raw\n";
    std::ofstream(dir / "short.mhd") << meta << "ElementDataFile = short.raw\n";
    for (const char* good : {"full.nrrd", "full.nhdr", "full.mhd"}) {
        const Image3 image = read_image(dir / good);
        ASSERT_EQ(image.values.size(), 8u) << good;
        EXPECT_EQ(image.values[7], 7.0f) << good;
    }
    for (const char* bad : {"short.nhdr", "short.mhd"}) {
        const std::string m = error_of([&] { (void)read_image(dir / bad); });
        EXPECT_NE(m.find(std::string(bad) + ": declares 32 bytes of voxels, its data file"), std::string::npos) << m;
        EXPECT_NE(m.find("short.raw holds 20"), std::string::npos) << m;
    }
}

TEST(ImageIo, BadFilesAreNamedErrors) {
    TempDir dir;
    auto expect = [](const fs::path& path, const std::string& fragment) {
        const std::string m = error_of([&] { (void)read_image(path); });
        EXPECT_NE(m.find(path.filename().string()), std::string::npos) << path << ": " << m;
        EXPECT_NE(m.find(fragment), std::string::npos) << path << ": " << m;
    };
    expect(dir / "missing.nii.gz", "no such file");
    expect(dir / "image.png", "unknown image extension");
    {
        std::ofstream(dir / "garbage.nii") << "not an image at all";
        std::ofstream(dir / "garbage.mha") << "ObjectType = Image\nNDims = 3\nDimSize = 1000 1000 1000\n"
                                              "ElementType = MET_FLOAT\nElementDataFile = LOCAL\n";
    }
    expect(dir / "garbage.nii", "garbage.nii: ");
    // No BinaryData key: text voxels for MetaIO, which may take fewer bytes than the binary.
    expect(dir / "garbage.mha", "declares 4000000000 bytes of voxels, more than 8192 times the file's 102 bytes");
    const Image3 image = oblique_image();
    write_image(dir / "cut.nrrd", image, PixelKind::Intensity);
    fs::resize_file(dir / "cut.nrrd", fs::file_size(dir / "cut.nrrd") / 2);
    expect(dir / "cut.nrrd", "compressed voxels are corrupt or end early");
    write_image(dir / "cut.nii.gz", image, PixelKind::Intensity);
    fs::resize_file(dir / "cut.nii.gz", fs::file_size(dir / "cut.nii.gz") - 12);
    expect(dir / "cut.nii.gz", "end early");
    write_image(dir / "cut.mha", image, PixelKind::Intensity);
    fs::resize_file(dir / "cut.mha", fs::file_size(dir / "cut.mha") - 30);
    expect(dir / "cut.mha", "cut.mha: ");
    // Bytes after the stream, the header's CompressedDataSize grown to take them: MetaIO would
    // inflate into uninitialised voxels.
    write_image(dir / "long.mha", image, PixelKind::Intensity);
    {
        std::ifstream in(dir / "long.mha", std::ios::binary);
        std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        const auto key = text.find("CompressedDataSize = ");
        ASSERT_NE(key, std::string::npos);
        const auto end = text.find('\n', key);
        const long size = std::stol(text.substr(key + 21, end - key - 21));
        text = text.substr(0, key + 21) + std::to_string(size + 5) + text.substr(end) + "12345";
        std::ofstream(dir / "long.mha", std::ios::binary) << text;
        expect(dir / "long.mha", fmt::format("the compressed voxels take {} bytes, the header's CompressedDataSize says {}",
                                             size, size + 5));
    }
    write_image(dir / "cut.nii", image, PixelKind::Intensity);
    fs::resize_file(dir / "cut.nii", fs::file_size(dir / "cut.nii") - 40);
    expect(dir / "cut.nii", "truncated");
    const std::string m = error_of([&] { write_image(dir / "no" / "such" / "dir.nii", image, PixelKind::Intensity); });
    EXPECT_NE(m.find("dir.nii"), std::string::npos) << m;
    EXPECT_TRUE(is_image_path("A.NII.GZ"));
    EXPECT_FALSE(is_image_path("a.gz"));
}

// Inputs the fuzz targets found (tests/data/fuzz_findings): a NIfTI whose geometry is not finite
// (ITK's SVD aborted the process on it), malformed NRRD and MetaImage headers (ITK leaks on them,
// scripts/lsan.supp), a MetaImage header key longer than MetaIO's buffer (it overflowed it) and
// one with NDims in the billions (MetaIO hung reading as many values), and MetaImage headers
// that MetaIO reads differently from how they look: a CompressedDataSize of terabytes (MetaIO
// allocated it), a data file name of non-ASCII bytes and values with NUL bytes (MetaIO corrupted
// its heap), CompressedData "Tru" (true for MetaIO, which read a corrupt stream into
// uninitialised voxels; likewise without a CompressedDataSize), raw data shorter than declared
// after the header, a key given twice, a data file name with '%' (MetaIO formats it as a printf
// pattern: a crash), a text value longer than MetaIO's 255-byte buffer (it overflowed it), and a
// NRRD field of 1083 characters (NrrdIO's error message overflowed its stack buffer): each a
// clear error.
TEST(ImageIo, FuzzFindingsAreErrors) {
    const fs::path dir = fs::path(config::kTestDataDir) / "fuzz_findings";
    for (const auto& finding : {std::pair<const char*, const char*>{"image_nii-nonfinite-geometry.nii", "not finite"},
                                {"image_nrrd-malformed-header.nrrd", "image_nrrd-malformed-header.nrrd: "},
                                {"image_mha-malformed-header.mha", "image_mha-malformed-header.mha: "},
                                {"image_mha-long-header-key.mha", "not 'key = value'"},
                                {"image_mha-huge-ndims.mha", "NDims = 77057591664"},
                                {"image_nii-bad-header-size.nii", "header size field is 131420"},
                                {"image_mha-compressed-size-beyond-file.mha", "CompressedDataSize = 794877057591664 is not"},
                                {"image_mha-data-file-non-ascii.mha", "ElementDataFile is empty or has a control"},
                                {"image_mha-clearfields-heap.mha", "header line 8 has a value with a control character"},
                                {"image_mha-compressed-true-by-first-letter.mha", "compressed voxels are corrupt or end early"},
                                {"image_mha-raw-data-short.mha", "declares 240 bytes of voxels, the file holds 40 after its 111-byte header"},
                                {"image_mha-duplicate-key.mha", "gives NDims a second time"},
                                {"image_mha-compressed-without-size.mha", "compressed LOCAL data without a CompressedDataSize"},
                                {"image_mha-data-file-pattern.mha", "ElementDataFile 'Compr%sLOCAL' is a file list or pattern"},
                                {"image_nrrd-long-field-overflow.nrrd", "header line 3 has 1083 characters"},
                                // An ObjectType of 272 bytes: MetaIO strcpy'd it into a 255-byte buffer.
                                {"image_mha-long-string-value.mha", "header line 1: the value of ObjectType has 272 characters"},
                                // Little-endian header size, big-endian dim[0]: the NIfTI library swaps by dim[0]
                                // (the check read the geometry unswapped; vnl aborted on the true values).
                                {"image_nii-swapped-by-dim0.nii", "the NIfTI header's sform is not finite or beyond"}}) {
        const fs::path file = dir / finding.first;  // clang 14 captures no structured binding
        const std::string m = error_of([&] { (void)read_image(file); });
        EXPECT_NE(m.find(finding.second), std::string::npos) << file << ": " << m;
    }
}

}  // namespace
}  // namespace bcid::imaging::test
