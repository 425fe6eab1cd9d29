// Tests of raster_image: drawing, text extent, downsampling, and the PNG file read back by VTK.
#include <bcid/metrics/raster_image.hpp>

#include <bcid/core/error.hpp>
#include <bcid/metrics/bitmap_font.hpp>

#include <gtest/gtest.h>
#include <vtkImageData.h>
#include <vtkPNGReader.h>
#include <vtkSmartPointer.h>

#include <filesystem>
#include <fstream>

namespace bcid::metrics {
namespace {

namespace fs = std::filesystem;

constexpr Rgb kRed{255, 0, 0};

TEST(FigureRasterImage, RectanglesAndLinesAreClipped) {
    RgbImage image(20, 10);
    fill_rect(image, -5, -5, 10, 10, kRed);  // covers 0..4 x 0..4
    EXPECT_EQ(image.at(4, 4).r, 255);
    EXPECT_EQ(image.at(4, 4).g, 0);
    EXPECT_EQ(image.at(5, 5).g, 255);
    draw_line(image, 0, 8.5, 100, 8.5, 1.0, kRed);  // row 8, clipped at the right
    EXPECT_EQ(image.at(19, 8).g, 0);
    EXPECT_EQ(image.at(19, 7).g, 255);
    image.set(100, 100, kRed);  // outside: ignored
}

TEST(FigureRasterImage, TextHasItsMeasuredExtent) {
    const std::string text = "Pa 10";
    const int scale = 2;
    RgbImage image(text_width(text, scale) + 4, text_height(scale) + 4);
    draw_text(image, 2, 2, text, scale, {0, 0, 0});
    int x_min = image.width, x_max = -1, y_max = -1;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x)
            if (image.at(x, y).r == 0) {
                x_min = std::min(x_min, x);
                x_max = std::max(x_max, x);
                y_max = std::max(y_max, y);
            }
    EXPECT_EQ(x_min, 2);                                // 'P' starts in its first column
    EXPECT_EQ(x_max, 2 + text_width(text, scale) - 1);  // '0' ends in its last column
    EXPECT_LT(y_max, 2 + 7 * scale);                    // no descender in "Pa 10"
    EXPECT_EQ(text_width(text, 1), 5 * (kGlyphWidth + 1) - 1);
    RgbImage vertical(text_height(scale) + 4, text_width(text, scale) + 4);
    draw_text_vertical(vertical, 2, 2, text, scale, {0, 0, 0});
    int dark = 0;
    for (size_t i = 0; i < vertical.pixels.size(); ++i) dark += vertical.pixels[i] == 0;
    int dark_horizontal = 0;
    for (size_t i = 0; i < image.pixels.size(); ++i) dark_horizontal += image.pixels[i] == 0;
    EXPECT_EQ(dark, dark_horizontal);  // the same pixels, turned
}

TEST(FigureRasterImage, DownsamplingAveragesBlocks) {
    RgbImage image(4, 2, {0, 0, 0});
    image.set(0, 0, {255, 255, 255});
    image.set(1, 1, {255, 255, 255});
    const RgbImage small = downsample(image, 2);
    EXPECT_EQ(small.width, 2);
    EXPECT_EQ(small.height, 1);
    EXPECT_EQ(small.at(0, 0).r, 128);  // (2 * 255 + 2) / 4
    EXPECT_EQ(small.at(1, 0).r, 0);
}

TEST(FigureRasterImage, PngHasTheImageSizeAndPixels) {
    const fs::path dir = fs::temp_directory_path() / "bcid_test_raster_image";
    fs::create_directories(dir);
    const fs::path path = dir / "image.png";
    RgbImage image(37, 21);
    image.set(0, 0, kRed);  // top left
    write_png(path, image);
    std::ifstream in(path, std::ios::binary);
    unsigned char header[24];
    in.read(reinterpret_cast<char*>(header), 24);
    EXPECT_EQ(header[1], 'P');
    const auto be32 = [&](int o) {
        return (header[o] << 24) | (header[o + 1] << 16) | (header[o + 2] << 8) | header[o + 3];
    };
    EXPECT_EQ(be32(16), 37);
    EXPECT_EQ(be32(20), 21);
    auto reader = vtkSmartPointer<vtkPNGReader>::New();
    reader->SetFileName(path.string().c_str());
    reader->Update();
    int dims[3];
    reader->GetOutput()->GetDimensions(dims);
    EXPECT_EQ(dims[0], 37);
    EXPECT_EQ(dims[1], 21);
    // VTK's row 0 is the bottom: the red pixel is in its last row.
    EXPECT_EQ(reader->GetOutput()->GetScalarComponentAsDouble(0, 20, 0, 1), 0.0);
    EXPECT_EQ(reader->GetOutput()->GetScalarComponentAsDouble(0, 0, 0, 1), 255.0);
    fs::remove_all(dir);
}

TEST(FigureRasterImage, UnwritablePathNamesTheFile) {
    try {
        write_png("/nonexistent-bcid-dir/image.png", RgbImage(2, 2));
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent-bcid-dir/image.png"), std::string::npos);
    }
}

}  // namespace
}  // namespace bcid::metrics
