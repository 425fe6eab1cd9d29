// RGB raster drawing (rectangles, lines, bitmap text), downsampling and PNG output.
#include <bcid/metrics/raster_image.hpp>

#include "../mesh/io/vtk_convert.hpp"

#include <bcid/core/atomic_file.hpp>
#include <bcid/core/error.hpp>
#include <bcid/metrics/bitmap_font.hpp>

#include <vtkImageData.h>
#include <vtkPNGWriter.h>
#include <vtkSmartPointer.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace bcid::metrics {

RgbImage::RgbImage(int w, int h, Rgb background)
    : width(w), height(h), pixels(static_cast<size_t>(w) * static_cast<size_t>(h) * 3) {
    BCID_ASSERT(w > 0 && h > 0, "image without pixels");
    for (size_t i = 0; i < pixels.size(); i += 3) {
        pixels[i] = background.r;
        pixels[i + 1] = background.g;
        pixels[i + 2] = background.b;
    }
}

Rgb RgbImage::at(int x, int y) const {
    BCID_ASSERT(x >= 0 && x < width && y >= 0 && y < height, "pixel outside the image");
    const size_t i = (static_cast<size_t>(y) * static_cast<size_t>(width) + x) * 3;
    return {pixels[i], pixels[i + 1], pixels[i + 2]};
}

void RgbImage::set(int x, int y, Rgb c) {
    if (x < 0 || x >= width || y < 0 || y >= height) return;
    const size_t i = (static_cast<size_t>(y) * static_cast<size_t>(width) + x) * 3;
    pixels[i] = c.r;
    pixels[i + 1] = c.g;
    pixels[i + 2] = c.b;
}

void fill_rect(RgbImage& image, int x, int y, int w, int h, Rgb colour) {
    for (int j = std::max(0, y); j < std::min(image.height, y + h); ++j)
        for (int i = std::max(0, x); i < std::min(image.width, x + w); ++i) image.set(i, j, colour);
}

void draw_line(RgbImage& image, double x0, double y0, double x1, double y1, double thickness,
               Rgb colour) {
    // Every pixel whose centre lies within thickness / 2 of the segment.
    const double r = 0.5 * thickness;
    const int xa = static_cast<int>(std::floor(std::min(x0, x1) - r));
    const int xb = static_cast<int>(std::ceil(std::max(x0, x1) + r));
    const int ya = static_cast<int>(std::floor(std::min(y0, y1) - r));
    const int yb = static_cast<int>(std::ceil(std::max(y0, y1) + r));
    const double dx = x1 - x0, dy = y1 - y0, len2 = dx * dx + dy * dy;
    for (int y = std::max(0, ya); y <= std::min(image.height - 1, yb); ++y)
        for (int x = std::max(0, xa); x <= std::min(image.width - 1, xb); ++x) {
            const double px = x + 0.5 - x0, py = y + 0.5 - y0;
            const double t = len2 > 0.0 ? std::clamp((px * dx + py * dy) / len2, 0.0, 1.0) : 0.0;
            const double ex = px - t * dx, ey = py - t * dy;
            if (ex * ex + ey * ey <= r * r) image.set(x, y, colour);
        }
}

int text_width(const std::string& text, int scale) {
    // One blank font column between glyphs, none after the last.
    return text.empty() ? 0 : scale * (static_cast<int>(text.size()) * (kGlyphWidth + 1) - 1);
}

int text_height(int scale) {
    return scale * kGlyphHeight;
}

void draw_text(RgbImage& image, int x, int y, const std::string& text, int scale, Rgb colour) {
    for (size_t k = 0; k < text.size(); ++k) {
        const auto& rows = glyph(text[k]);
        const int gx = x + static_cast<int>(k) * (kGlyphWidth + 1) * scale;
        for (int row = 0; row < kGlyphHeight; ++row)
            for (int col = 0; col < kGlyphWidth; ++col)
                if (rows[static_cast<size_t>(row)] & (1u << (kGlyphWidth - 1 - col)))
                    fill_rect(image, gx + col * scale, y + row * scale, scale, scale, colour);
    }
}

void draw_text_vertical(RgbImage& image, int x, int y, const std::string& text, int scale,
                        Rgb colour) {
    // Font pixel (col, row) of a glyph drawn upright at (u, v) goes to (x + v, y + W - 1 - u).
    const int w = text_width(text, scale);
    for (size_t k = 0; k < text.size(); ++k) {
        const auto& rows = glyph(text[k]);
        const int gu = static_cast<int>(k) * (kGlyphWidth + 1) * scale;
        for (int row = 0; row < kGlyphHeight; ++row)
            for (int col = 0; col < kGlyphWidth; ++col)
                if (rows[static_cast<size_t>(row)] & (1u << (kGlyphWidth - 1 - col)))
                    fill_rect(image, x + row * scale, y + w - (gu + (col + 1) * scale), scale,
                              scale, colour);
    }
}

RgbImage downsample(const RgbImage& image, int factor) {
    BCID_ASSERT(factor > 0 && image.width % factor == 0 && image.height % factor == 0,
                "image size not a multiple of the factor");
    RgbImage out(image.width / factor, image.height / factor);
    const int n = factor * factor;
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x) {
            int sum[3] = {0, 0, 0};
            for (int j = 0; j < factor; ++j)
                for (int i = 0; i < factor; ++i) {
                    const Rgb c = image.at(x * factor + i, y * factor + j);
                    sum[0] += c.r;
                    sum[1] += c.g;
                    sum[2] += c.b;
                }
            out.set(x, y,
                    {static_cast<std::uint8_t>((sum[0] + n / 2) / n),
                     static_cast<std::uint8_t>((sum[1] + n / 2) / n),
                     static_cast<std::uint8_t>((sum[2] + n / 2) / n)});
        }
    return out;
}

void write_png(const std::filesystem::path& path, const RgbImage& image) {
    const std::string source = path.string();
    write_atomically(path, [&](const std::filesystem::path& temporary) {
        mesh::io::detail::VtkErrorCapture capture;
        auto data = vtkSmartPointer<vtkImageData>::New();
        data->SetDimensions(image.width, image.height, 1);
        data->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
        auto* dst = static_cast<std::uint8_t*>(data->GetScalarPointer());
        const size_t row = static_cast<size_t>(image.width) * 3;
        for (int y = 0; y < image.height; ++y)  // VTK's first row is the bottom one
            std::memcpy(dst + static_cast<size_t>(image.height - 1 - y) * row,
                        image.pixels.data() + static_cast<size_t>(y) * row, row);
        auto writer = vtkSmartPointer<vtkPNGWriter>::New();
        capture.watch(writer);
        writer->SetInputData(data);
        const std::string name = temporary.string();
        writer->SetFileName(name.c_str());
        writer->Write();
        capture.throw_if_failed(writer, source, "cannot write the PNG file");
    });
}

}  // namespace bcid::metrics
