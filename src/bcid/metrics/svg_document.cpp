// SVG markup assembly and text file output.
#include <bcid/metrics/svg_document.hpp>

#include <bcid/core/atomic_file.hpp>
#include <bcid/core/error.hpp>

#include <fmt/format.h>


namespace bcid::metrics {

std::string xml_escape(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            case '\'':
                out += "&apos;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

SvgDocument::SvgDocument(int width, int height) : m_width(width), m_height(height) {
    rect(0, 0, width, height, R"(fill="white")");
}

void SvgDocument::add(const std::string& markup) {
    m_body += markup + "\n";
}

void SvgDocument::line(double x0, double y0, double x1, double y1, const std::string& style) {
    add(fmt::format(R"(<line x1="{:.2f}" y1="{:.2f}" x2="{:.2f}" y2="{:.2f}" {}/>)", x0, y0, x1, y1,
                    style));
}

void SvgDocument::rect(double x, double y, double width, double height, const std::string& style) {
    add(fmt::format(R"(<rect x="{:.2f}" y="{:.2f}" width="{:.2f}" height="{:.2f}" {}/>)", x, y,
                    width, height, style));
}

void SvgDocument::text(double x, double y, const std::string& text, double size,
                       const std::string& anchor, const std::string& style, double rotate_deg) {
    const std::string rotate =
        rotate_deg == 0.0
            ? ""
            : fmt::format(R"~( transform="rotate({:.1f} {:.2f} {:.2f})")~", rotate_deg, x, y);
    add(fmt::format(
        R"(<text x="{:.2f}" y="{:.2f}" font-family="DejaVu Sans, Helvetica, Arial, sans-serif" font-size="{:.1f}" text-anchor="{}"{} {}>{}</text>)",
        x, y, size, anchor, rotate, style, xml_escape(text)));
}

std::string SvgDocument::str() const {
    return fmt::format(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"{0}\" height=\"{1}\" "
        "viewBox=\"0 0 {0} {1}\">\n{2}</svg>\n",
        m_width, m_height, m_body);
}

void write_text_file(const std::filesystem::path& path, const std::string& text) {
    write_file_atomically(path, text);
}

}  // namespace bcid::metrics
