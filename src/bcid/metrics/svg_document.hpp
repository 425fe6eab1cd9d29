// A minimal SVG 1.1 writer for the vector figures: elements appended as text, sizes in pixels.
#pragma once

#include <filesystem>
#include <string>

namespace bcid::metrics {

/// Text with &, <, >, " and ' replaced by XML entities.
std::string xml_escape(const std::string& text);

/// An SVG document of fixed pixel size on a white background, built element by element.
class SvgDocument {
public:
    /// Empty document of `width` x `height` pixels (white background rectangle).
    SvgDocument(int width, int height);

    /// Appends raw SVG markup (one or more elements).
    void add(const std::string& markup);
    /// Appends a line from (x0, y0) to (x1, y1); `style` holds extra attributes.
    void line(double x0, double y0, double x1, double y1, const std::string& style);
    /// Appends a rectangle with top-left (x, y).
    void rect(double x, double y, double width, double height, const std::string& style);
    /// Appends escaped `text` at (x, y) (baseline), font size in pixels, anchor start, middle
    /// or end; `rotate_deg` turns it about (x, y).
    void text(double x, double y, const std::string& text, double size,
              const std::string& anchor = "start", const std::string& style = "",
              double rotate_deg = 0.0);

    /// The complete document (XML declaration, svg element, the elements, closing tag).
    [[nodiscard]] std::string str() const;

private:
    int m_width;
    int m_height;
    std::string m_body;
};

/// Writes `text` to `path` through a temporary file and a rename; throws bcid::Error naming
/// `path` on failure.
void write_text_file(const std::filesystem::path& path, const std::string& text);

}  // namespace bcid::metrics
