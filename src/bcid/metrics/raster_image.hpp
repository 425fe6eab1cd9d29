// An RGB raster image for the figures: filled rectangles and lines, bitmap text, box-filter
// downsampling (for anti-aliasing) and PNG output.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace bcid::metrics {

/// An 8-bit RGB colour.
struct Rgb {
    std::uint8_t r = 0;
    std::uint8_t g = 0;
    std::uint8_t b = 0;
};

/// Row-major RGB pixels, top row first.
struct RgbImage {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> pixels;  ///< (height x width x 3)

    /// Image of `width` x `height` pixels filled with `background`.
    RgbImage(int width, int height, Rgb background = {255, 255, 255});

    /// The pixel (x, y) (column, row from the top); x and y must be inside.
    [[nodiscard]] Rgb at(int x, int y) const;
    /// Sets the pixel (x, y) if it is inside the image; does nothing otherwise.
    void set(int x, int y, Rgb colour);
};

/// Fills the rectangle of `width` x `height` pixels with top-left corner (x, y), clipped.
void fill_rect(RgbImage& image, int x, int y, int width, int height, Rgb colour);

/// Draws a straight line of `thickness` pixels from (x0, y0) to (x1, y1), clipped.
void draw_line(RgbImage& image, double x0, double y0, double x1, double y1, double thickness,
               Rgb colour);

/// Width (pixels) of `text` drawn with draw_text at `scale` (pixels per font pixel).
int text_width(const std::string& text, int scale);

/// Height (pixels) of a line of text at `scale`, descenders included.
int text_height(int scale);

/// Draws `text` with the bitmap font, top-left corner at (x, y), `scale` pixels per font pixel.
void draw_text(RgbImage& image, int x, int y, const std::string& text, int scale, Rgb colour);

/// Draws `text` turned 90 degrees counter-clockwise (reading upwards), its box's top-left
/// corner at (x, y).
void draw_text_vertical(RgbImage& image, int x, int y, const std::string& text, int scale,
                        Rgb colour);

/// The image shrunk by an integer `factor` (each output pixel the mean of factor^2 pixels);
/// width and height must be multiples of factor.
RgbImage downsample(const RgbImage& image, int factor);

/// Writes `image` as an 8-bit RGB PNG (VTK's PNG writer) through a temporary file and a rename;
/// throws bcid::Error naming `path` on failure.
void write_png(const std::filesystem::path& path, const RgbImage& image);

}  // namespace bcid::metrics
