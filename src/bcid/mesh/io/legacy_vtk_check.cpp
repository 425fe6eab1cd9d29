// Checking a legacy .vtk file's declared counts and cell lists before VTK's reader trusts them:
// vtkCellArray::AppendLegacyFormat follows each cell's stored size without a bound.
#include "legacy_vtk_check.hpp"

#include "input_guard.hpp"

#include <bcid/core/error.hpp>
#include <bcid/core/input_limits.hpp>

#include <vtkCellType.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <charconv>
#include <cstdint>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>

namespace bcid::mesh::io::detail {

namespace {

std::string lower(std::string_view s) {
    std::string out(s);
    std::transform(out.begin(), out.end(), out.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return out;
}

// Bytes per binary value of a legacy data type, 0 for "bit" (packed), nothing if unknown.
std::optional<std::int64_t> type_size(const std::string& type) {
    if (type == "bit") return 0;
    if (type == "unsigned_char" || type == "char" || type == "signed_char") return 1;
    if (type == "short" || type == "unsigned_short") return 2;
    if (type == "int" || type == "unsigned_int" || type == "float" || type == "vtkidtype")
        return 4;
    if (type == "long" || type == "unsigned_long" || type == "double" || type == "vtktypeint64" ||
        type == "vtktypeuint64")
        return 8;
    return std::nullopt;
}

class LegacyScanner {
public:
    static constexpr size_t kMaxWord = 255;

    LegacyScanner(std::string bytes, std::string source)
        : m_bytes(std::move(bytes)), m_source(std::move(source)) {}

    void run(LegacyDataset expected) {
        header(expected);
        for (std::string key = lower(word()); !key.empty(); key = lower(word())) {
            if (key == "points") {
                m_points = count("POINTS", kMaxInputPoints);
                data(m_points, 3, word(), "POINTS");
            } else if (key == "field") {
                field();
            } else if (key == "metadata") {
                metadata();
            } else if (key == "cells" || key == "vertices" || key == "lines" ||
                       key == "polygons" || key == "triangle_strips") {
                cells(key);
            } else if (key == "cell_types") {
                cell_types();
            } else if (key == "point_data" || key == "cell_data") {
                m_tuples = count(key == "point_data" ? "POINT_DATA" : "CELL_DATA",
                                 std::max(kMaxInputPoints, kMaxInputCells));
            } else if (m_tuples >= 0) {
                attribute(key);
            } else {
                bad("unknown section '{}'", key);
            }
        }
        if (m_cell_types >= 0 && m_cell_types != m_cells)
            bad("CELL_TYPES lists {} cells, CELLS {}", m_cell_types, m_cells);
        if (expected == LegacyDataset::UnstructuredGrid && m_cells > 0 && m_cell_types < 0)
            bad("{} cells but no CELL_TYPES section", m_cells);
    }

private:
    template <typename... Args>
    [[noreturn]] void bad(fmt::format_string<Args...> format, Args&&... args) const {
        fail("{}: malformed legacy VTK file: {}", m_source,
             fmt::format(format, std::forward<Args>(args)...));
    }

    std::string_view line() {
        if (m_pos >= m_bytes.size()) bad("the file ends in its header");
        const size_t end = std::min(m_bytes.find('\n', m_pos), m_bytes.size());
        std::string_view text(m_bytes.data() + m_pos, end - m_pos);
        m_pos = std::min(end + 1, m_bytes.size());
        if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
        return text;
    }

    // The next whitespace-separated token, or "" at the end of the file.
    std::string_view word() {
        while (m_pos < m_bytes.size() && std::isspace(static_cast<unsigned char>(m_bytes[m_pos])))
            ++m_pos;
        const size_t begin = m_pos;
        while (m_pos < m_bytes.size() && !std::isspace(static_cast<unsigned char>(m_bytes[m_pos])))
            ++m_pos;
        // VTK reads a keyword or a name into 256 bytes and takes the rest as the next word.
        if (m_pos - begin > kMaxWord)
            bad("a word of {} characters at byte {} (VTK reads at most {})", m_pos - begin, begin,
                kMaxWord);
        return {m_bytes.data() + begin, m_pos - begin};
    }

    // An ASCII value of `type` as VTK's stream reads it without failing: a decimal integer in
    // the type's range, or a decimal number that does not overflow a float or a double. A
    // value the stream refuses leaves it failed, and VTK's later loops never end.
    void ascii_value(std::string_view token, const std::string& type, const char* what) const {
        const auto refuse = [&] { bad("{}: '{}' is not a {} value", what, token.substr(0, 40), type); };
        std::string_view digits = token;
        if (!digits.empty() && (digits.front() == '+' || digits.front() == '-')) digits.remove_prefix(1);
        if (type == "float" || type == "double") {
            size_t at = 0, mantissa = 0;
            while (at < digits.size() && std::isdigit(static_cast<unsigned char>(digits[at]))) ++at, ++mantissa;
            if (at < digits.size() && digits[at] == '.') {
                ++at;
                while (at < digits.size() && std::isdigit(static_cast<unsigned char>(digits[at]))) ++at, ++mantissa;
            }
            if (mantissa == 0) refuse();
            if (at < digits.size() && (digits[at] == 'e' || digits[at] == 'E')) {
                ++at;
                if (at < digits.size() && (digits[at] == '+' || digits[at] == '-')) ++at;
                const size_t exponent = at;
                while (at < digits.size() && std::isdigit(static_cast<unsigned char>(digits[at]))) ++at;
                if (at == exponent) refuse();
            }
            if (at != digits.size()) refuse();
            // The stream converts with strtof/strtod in the C locale and fails on overflow only.
            const std::string text(token);
            const bool overflow = type == "float" ? std::isinf(std::strtof(text.c_str(), nullptr))
                                                  : std::isinf(std::strtod(text.c_str(), nullptr));
            if (overflow) refuse();
            return;
        }
        if (digits.empty() || !std::all_of(digits.begin(), digits.end(), [](char c) {
                return std::isdigit(static_cast<unsigned char>(c)) != 0;
            }))
            refuse();
        std::int64_t value = 0;
        const auto [end, error] = std::from_chars(token.data() + (token.front() == '+'),
                                                  token.data() + token.size(), value);
        if (error != std::errc() || end != token.data() + token.size()) refuse();
        const auto [low, high] = integer_range(type);
        if (value < low || value > high) refuse();
    }

    static std::pair<std::int64_t, std::int64_t> integer_range(const std::string& type) {
        if (type == "bit") return {0, 1};
        if (type == "unsigned_char") return {0, 255};
        if (type == "char" || type == "signed_char") return {-128, 127};
        if (type == "short") return {-32768, 32767};
        if (type == "unsigned_short") return {0, 65535};
        if (type == "int" || type == "vtkidtype") return {INT32_MIN, INT32_MAX};
        if (type == "unsigned_int") return {0, UINT32_MAX};
        return {0, INT64_MAX};  // 64-bit types, unsigned ones up to what int64 holds
    }

    std::int64_t integer(std::string_view token, const char* what) const {
        std::int64_t value = 0;
        const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
        if (token.empty() || error != std::errc() || end != token.data() + token.size())
            bad("{}: '{}' is not an integer", what, token);
        return value;
    }

    std::int64_t count(const char* what, std::int64_t limit) {
        const std::int64_t n = integer(word(), what);
        if (n < 0) bad("{} declares a negative count ({})", what, n);
        if (n > limit) fail("{}: {} declares {} items, more than bcid reads ({})", m_source, what, n, limit);
        return n;
    }

    // Skips `rows` x `components` values of `type`; binary data starts after the current line.
    void data(std::int64_t rows, std::int64_t components, std::string_view type_token,
              const char* what) {
        const std::string type = lower(type_token);
        const std::optional<std::int64_t> size = type_size(type);
        if (!size) bad("{}: unsupported data type '{}'", what, type_token);
        const std::int64_t values = rows * components;
        m_last_components = components;
        if (m_binary) {
            skip_line_before_binary();
            const std::int64_t bytes = *size == 0 ? (values + 7) / 8 : values * *size;
            if (bytes > static_cast<std::int64_t>(m_bytes.size() - m_pos))
                bad("{}: {} values of {} bytes, but {} bytes are left in the file", what, values,
                    *size, m_bytes.size() - m_pos);
            m_pos += static_cast<size_t>(bytes);
        } else {
            if (values > static_cast<std::int64_t>(m_bytes.size() - m_pos) / 2 + 1)
                bad("{}: {} values, more than the {} bytes left in the file hold", what, values,
                    m_bytes.size() - m_pos);
            for (std::int64_t i = 0; i < values; ++i) {
                const std::string_view token = word();
                if (token.empty()) bad("{}: the file ends after {} of {} values", what, i, values);
                ascii_value(token, type, what);
            }
        }
    }

    void skip_line() {
        const size_t end = m_bytes.find('\n', m_pos);
        m_pos = end == std::string::npos ? m_bytes.size() : end + 1;
    }

    // Before binary data VTK reads the rest of the line into 256 bytes; a longer rest fails
    // the stream, the data is never read and VTK walks uninitialised cell lists.
    // A line that ends the file leaves the stream at its end: VTK then reports the data
    // missing and crashes on its closed file (a fuzz finding, even for an empty cell list).
    void skip_line_before_binary() {
        const size_t end = std::min(m_bytes.find('\n', m_pos), m_bytes.size());
        if (end == m_bytes.size()) bad("the file ends before the binary data at byte {}", m_pos);
        if (end - m_pos > kMaxWord)
            bad("{} characters after the last word of the line at byte {} (VTK reads at most {})",
                end - m_pos, m_pos, kMaxWord);
        skip_line();
    }

    // One stored integer of a cell list: big-endian binary of `size` bytes, or an ASCII token.
    std::int64_t value(std::int64_t size, const char* what) {
        if (!m_binary) {
            const std::string_view token = word();
            if (token.empty()) bad("{}: the file ends in the list", what);
            return integer(token, what);
        }
        if (static_cast<std::int64_t>(m_bytes.size() - m_pos) < size)
            bad("{}: the file ends in the list", what);
        std::uint64_t v = 0;
        for (std::int64_t b = 0; b < size; ++b)
            v = (v << 8) | static_cast<unsigned char>(m_bytes[m_pos++]);
        if (size == 4) return static_cast<std::int32_t>(static_cast<std::uint32_t>(v));
        return static_cast<std::int64_t>(v);
    }

    void header(LegacyDataset expected) {
        const std::string_view first = line();
        constexpr std::string_view kMagic = "# vtk DataFile Version";
        if (first.substr(0, kMagic.size()) != kMagic)
            bad("the first line is not '{} x.y'", kMagic);
        std::string_view version = first.substr(kMagic.size());
        while (!version.empty() && version.front() == ' ') version.remove_prefix(1);
        while (!version.empty() && std::isspace(static_cast<unsigned char>(version.back())))
            version.remove_suffix(1);
        // VTK knows file versions 1.0 to 5.1 and misreads the sections of others.
        if (version.size() != 3 || version[0] < '1' || version[0] > '5' || version[1] != '.' ||
            !std::isdigit(static_cast<unsigned char>(version[2])))
            bad("file version '{}' (bcid reads 1.0 to 5.1)", version);
        m_new_cells = version[0] == '5';
        line();  // title
        const std::string format = lower(word());
        if (format != "ascii" && format != "binary")
            bad("the third line is '{}', not ASCII or BINARY", format);
        m_binary = format == "binary";
        if (lower(word()) != "dataset") bad("no DATASET line after the format");
        const std::string dataset = lower(word());
        const std::string wanted =
            expected == LegacyDataset::UnstructuredGrid ? "unstructured_grid" : "polydata";
        if (dataset != wanted)
            fail("{}: the legacy VTK file holds a {} dataset, expected {}", m_source, dataset,
                 wanted);
    }

    void field() {
        word();  // its name
        const std::int64_t arrays = count("FIELD", 1 << 16);
        for (std::int64_t a = 0; a < arrays; ++a) {
            const std::string name(word());
            if (name.empty()) bad("FIELD: the file ends after {} of {} arrays", a, arrays);
            if (name == "NULL_ARRAY") continue;
            const std::int64_t components = count("FIELD array", kMaxArrayComponents);
            const std::int64_t tuples =
                count("FIELD array", std::max(kMaxInputPoints, kMaxInputCells));
            data(tuples, components, word(), "FIELD array");
        }
    }

    // METADATA blocks (component names, information keys) end at an empty line; VTK reads as
    // many keys as INFORMATION declares, two lines each, and loops at the end of the file when
    // fewer are there.
    void metadata() {
        skip_line();
        std::int64_t keys = 0;
        std::int64_t key_lines = 0;  // lines after the INFORMATION line
        bool information = false;
        while (m_pos < m_bytes.size()) {
            // VTK ends the block at a line of length 0 as a C string: an empty line, or one
            // that starts with a NUL byte (a fuzz finding); "\r" or spaces do not end it.
            const size_t end = std::min(m_bytes.find('\n', m_pos), m_bytes.size());
            std::string_view text(m_bytes.data() + m_pos, end - m_pos);
            m_pos = std::min(end + 1, m_bytes.size());
            if (text.empty()) break;
            if (text.find('\0') != std::string_view::npos) bad("a METADATA line holds a NUL byte");
            while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back())))
                text.remove_suffix(1);
            if (!information && lower(text.substr(0, 15)) == "component_names") {
                // VTK takes the next line for each component's name, whatever it holds.
                for (std::int64_t c = 0; c < m_last_components; ++c) {
                    if (m_pos >= m_bytes.size()) bad("METADATA: the file ends in COMPONENT_NAMES");
                    const std::string_view name = line();
                    if (name.find('\0') != std::string_view::npos)
                        bad("a METADATA line holds a NUL byte");
                }
                continue;
            }
            if (text.empty()) continue;  // white space only: VTK ignores the line
            if (information) {
                // VTK loops on a key it cannot parse: NAME n LOCATION l, then DATA count v...
                const std::string words(text);
                std::istringstream in(words);
                std::string first, name, location, place;
                in >> first;
                if (key_lines % 2 == 0) {
                    in >> name >> location >> place;
                    if (first != "NAME" || location != "LOCATION" || place.empty())
                        bad("METADATA key line '{}' is not NAME n LOCATION l", words.substr(0, 60));
                } else {
                    std::int64_t count = -1;
                    in >> count;
                    std::int64_t values = 0;
                    // VTK reads the values with its stream: a word it cannot read fails it.
                    for (std::string v; in >> v; ++values) ascii_value(v, "double", "METADATA DATA");
                    if (first != "DATA" || count < 0 || values < count)
                        bad("METADATA data line '{}' does not hold its values", words.substr(0, 60));
                }
                ++key_lines;
            } else if (lower(text.substr(0, 11)) == "information") {
                std::string_view number = text.substr(11);
                while (!number.empty() && number.front() == ' ') number.remove_prefix(1);
                keys = integer(number, "METADATA INFORMATION");
                information = true;
            }
        }
        if (keys < 0 || 2 * keys > key_lines)
            bad("METADATA declares {} information keys, {} lines follow", keys, key_lines);
    }

    // CELLS n size with each cell's size then its nodes (before file version 5), or
    // CELLS offsets connectivity with OFFSETS and CONNECTIVITY lists (5.x).
    void cells(const std::string& key) {
        const std::string what = key;
        if (m_points < 0) bad("{} before POINTS", key);
        const std::int64_t first = count(what.c_str(), kMaxInputCells + 1);
        const std::int64_t second = count(what.c_str(), 16 * kMaxInputCells);
        if (m_new_cells) {
            if (first == 0 && second == 0) return;
            if (first < 1) bad("{}: {} offsets for {} node indices", key, first, second);
            if (lower(word()) != "offsets") bad("{}: no OFFSETS list", key);
            const std::int64_t offset_size = index_size(word(), "OFFSETS");
            skip_line_if_binary();
            std::int64_t previous = 0;
            for (std::int64_t i = 0; i < first; ++i) {
                const std::int64_t offset = value(offset_size, "OFFSETS");
                if ((i == 0 && offset != 0) || offset < previous || offset > second)
                    bad("{}: offset {} is {} (previous {}, {} node indices)", key, i, offset,
                        previous, second);
                previous = offset;
            }
            if (previous != second)
                bad("{}: the last offset is {}, not the {} node indices", key, previous, second);
            if (lower(word()) != "connectivity") bad("{}: no CONNECTIVITY list", key);
            const std::int64_t node_size = index_size(word(), "CONNECTIVITY");
            skip_line_if_binary();
            for (std::int64_t i = 0; i < second; ++i)
                node(value(node_size, "CONNECTIVITY"), key, "entry", i);
            add_cells(first - 1);
            return;
        }
        skip_line_if_binary();
        std::int64_t read = 0;
        for (std::int64_t c = 0; c < first; ++c) {
            if (read >= second) bad("{}: {} cells declared, the list ends after {}", key, first, c);
            const std::int64_t nodes = value(4, what.c_str());
            ++read;
            if (nodes < 0 || nodes > second - read)
                bad("{}: cell {} declares {} nodes, {} values are left in the list", key, c, nodes,
                    second - read);
            for (std::int64_t a = 0; a < nodes; ++a)
                node(value(4, what.c_str()), key, "cell", c);
            read += nodes;
        }
        if (read != second) bad("{}: {} cells use {} values, the list declares {}", key, first, read, second);
        add_cells(first);
    }

    std::int64_t index_size(std::string_view type, const char* what) {
        const std::string t = lower(type);
        if (t == "vtktypeint64") return 8;
        if (t == "vtktypeint32") return 4;
        bad("{}: unsupported index type '{}'", what, type);
    }

    void skip_line_if_binary() {
        if (m_binary) skip_line_before_binary();
    }

    // `kind` `number` ("cell 3") names where the index is stored.
    void node(std::int64_t index, const std::string& key, const char* kind,
              std::int64_t number) const {
        if (index < 0 || index >= m_points)
            bad("{}: {} {} refers to node {}, outside 0..{}", key, kind, number, index,
                m_points - 1);
    }

    void add_cells(std::int64_t n) {
        m_cells += n;
        if (m_cells > kMaxInputCells)
            fail("{}: the file declares {} cells, more than bcid reads ({})", m_source, m_cells,
                 kMaxInputCells);
    }

    void cell_types() {
        m_cell_types = count("CELL_TYPES", kMaxInputCells);
        skip_line_if_binary();
        for (std::int64_t c = 0; c < m_cell_types; ++c) {
            const std::int64_t type = value(4, "CELL_TYPES");
            if (type < 0 || type >= VTK_NUMBER_OF_CELL_TYPES || type == VTK_POLYHEDRON)
                bad("CELL_TYPES: cell {} has type {}, which bcid does not read", c, type);
        }
    }

    // One array of a POINT_DATA or CELL_DATA section of m_tuples rows.
    void attribute(const std::string& key) {
        if (key == "scalars") {
            word();  // name
            const std::string_view type = word();
            std::string_view next = word();
            std::int64_t components = 1;
            if (lower(next) != "lookup_table") {
                components = integer(next, "SCALARS");
                if (components < 1 || components > kMaxArrayComponents)
                    bad("SCALARS: {} components", components);
                next = word();
            }
            if (lower(next) != "lookup_table") bad("SCALARS: no LOOKUP_TABLE line");
            word();  // table name
            data(m_tuples, components, type, "SCALARS");
        } else if (key == "vectors" || key == "normals" || key == "tensors" ||
                   key == "tensors6" || key == "global_ids" || key == "pedigree_ids") {
            word();  // name
            const std::int64_t components = key == "tensors"    ? 9
                                            : key == "tensors6" ? 6
                                            : key[0] == 'g' || key[0] == 'p' ? 1
                                                                              : 3;
            data(m_tuples, components, word(), "attribute");
        } else if (key == "texture_coordinates") {
            word();
            const std::int64_t dimension = count("TEXTURE_COORDINATES", 3);
            data(m_tuples, dimension, word(), "TEXTURE_COORDINATES");
        } else if (key == "color_scalars") {
            word();
            const std::int64_t components = count("COLOR_SCALARS", kMaxArrayComponents);
            data(m_tuples, components, m_binary ? "unsigned_char" : "float", "COLOR_SCALARS");
        } else if (key == "lookup_table") {
            word();
            const std::int64_t size = count("LOOKUP_TABLE", kMaxInputCells);
            data(size, 4, m_binary ? "unsigned_char" : "float", "LOOKUP_TABLE");
        } else {
            bad("unknown data attribute '{}'", key);
        }
    }

    std::string m_bytes;
    std::string m_source;
    size_t m_pos = 0;
    bool m_binary = false;
    bool m_new_cells = false;
    std::int64_t m_points = -1;
    std::int64_t m_cells = 0;
    std::int64_t m_cell_types = -1;
    std::int64_t m_tuples = -1;  // rows of the current POINT_DATA or CELL_DATA section
    std::int64_t m_last_components = 0;  // of the last array read: COMPONENT_NAMES lines
};

}  // namespace

void check_legacy_vtk(const std::filesystem::path& path, LegacyDataset expected) {
    LegacyScanner(read_input_bytes(path), path.string()).run(expected);
}

}  // namespace bcid::mesh::io::detail
