// Checking STL triangle counts and OBJ indices before VTK's readers follow them.
#include "surface_file_check.hpp"

#include "input_guard.hpp"

#include <bcid/core/error.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>

namespace bcid::mesh::io::detail {

namespace fs = std::filesystem;

void check_stl(const fs::path& path) {
    const std::string bytes = read_input_bytes(path);
    // vtkSTLReader takes a file with a byte outside printable ASCII in its start as binary.
    const std::string_view start = std::string_view(bytes).substr(0, 256);
    const bool binary = std::any_of(start.begin(), start.end(), [](char c) {
        const auto u = static_cast<unsigned char>(c);
        return u > 127 || (u < 32 && u != '\n' && u != '\r' && u != '\t');
    });
    if (!binary) return;
    if (bytes.size() < 84) fail("{}: a binary STL file of {} bytes has no header", path.string(), bytes.size());
    std::uint32_t triangles = 0;
    for (int b = 3; b >= 0; --b)
        triangles = (triangles << 8) | static_cast<unsigned char>(bytes[80 + static_cast<size_t>(b)]);
    const std::uintmax_t room = (bytes.size() - 84) / 50;
    if (triangles > room)
        fail("{}: the binary STL header declares {} triangles, the file holds {}", path.string(),
             triangles, room);
}

void check_obj(const fs::path& path) {
    const std::string source = path.string();
    const std::string bytes = read_input_bytes(path);
    // Counts of v, vt, vn over the whole file: references may come before definitions.
    std::array<std::int64_t, 3> defined{0, 0, 0};
    const auto lines = [&bytes](auto&& visit) {
        std::int64_t number = 0;
        for (size_t begin = 0; begin < bytes.size(); ++number) {
            const size_t end = std::min(bytes.find('\n', begin), bytes.size());
            std::string_view text(bytes.data() + begin, end - begin);
            while (!text.empty() && (text.front() == ' ' || text.front() == '\t'))
                text.remove_prefix(1);
            visit(text, number + 1);
            begin = end + 1;
        }
    };
    lines([&](std::string_view text, std::int64_t) {
        if (text.substr(0, 2) == "v " || text.substr(0, 2) == "v\t") ++defined[0];
        if (text.substr(0, 3) == "vt " || text.substr(0, 3) == "vt\t") ++defined[1];
        if (text.substr(0, 3) == "vn " || text.substr(0, 3) == "vn\t") ++defined[2];
    });
    constexpr std::array<const char*, 3> kWhat{"vertex", "texture coordinate", "normal"};
    lines([&](std::string_view text, std::int64_t line) {
        if (text.size() < 2 || (text[0] != 'f' && text[0] != 'l' && text[0] != 'p') ||
            (text[1] != ' ' && text[1] != '\t'))
            return;
        size_t at = 1;
        int form = -1;  // which of vt, vn the face's corners give (bits 1, 2): all the same
        while (at < text.size()) {
            at = text.find_first_not_of(" \t\r", at);
            if (at == std::string_view::npos) break;
            const size_t end = std::min(text.find_first_of(" \t\r", at), text.size());
            const std::string_view corner = text.substr(at, end - at);
            // v, v/vt, v/vt/vn or v//vn; vtkOBJReader misreads a trailing '/' or mixed corners.
            if (corner.back() == '/')
                fail("{}: line {}: corner '{}' ends with '/'", source, line, corner);
            const size_t first = corner.find('/');
            const size_t second = first == std::string_view::npos ? first : corner.find('/', first + 1);
            const int this_form =
                (first != std::string_view::npos && second != first + 1 ? 1 : 0) |
                (second != std::string_view::npos ? 2 : 0);
            if (form >= 0 && this_form != form)
                fail("{}: line {}: corner '{}' gives other indices than the first corner", source,
                     line, corner);
            form = this_form;
            size_t part_begin = 0;
            for (size_t k = 0; k < 3 && part_begin <= corner.size(); ++k) {
                const size_t slash = std::min(corner.find('/', part_begin), corner.size());
                const std::string_view part = corner.substr(part_begin, slash - part_begin);
                part_begin = slash + 1;
                if (part.empty() && k > 0) continue;
                std::int64_t index = 0;
                const auto [ptr, error] = std::from_chars(part.data(), part.data() + part.size(), index);
                if (error != std::errc() || ptr != part.data() + part.size())
                    fail("{}: line {}: '{}' is not a {} index", source, line, part, kWhat[k]);
                if (index < 1 || index > defined[k])
                    fail("{}: line {}: {} index {} is outside 1..{} (relative indices are not read)",
                         source, line, kWhat[k], index, defined[k]);
                if (slash == corner.size()) break;
            }
            at = end;
        }
    });
}

}  // namespace bcid::mesh::io::detail
