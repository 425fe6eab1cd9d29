// Parsing text point tables line by line (std::from_chars: locale independent, exact).
#include "point_table.hpp"

#include "input_guard.hpp"

#include <bcid/core/error.hpp>
#include <bcid/core/input_limits.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bcid::mesh::io::detail {

namespace {

constexpr std::string_view kSeparators = " \t,;\r";
constexpr std::string_view kUnnamedColumn = "(unnamed)";

std::vector<std::string_view> split_fields(std::string_view line) {
    if (const auto hash = line.find('#'); hash != std::string_view::npos)
        line = line.substr(0, hash);
    std::vector<std::string_view> fields;
    size_t begin = line.find_first_not_of(kSeparators);
    while (begin != std::string_view::npos) {
        const size_t end = std::min(line.find_first_of(kSeparators, begin), line.size());
        fields.push_back(line.substr(begin, end - begin));
        begin = line.find_first_not_of(kSeparators, end);
    }
    return fields;
}

// The number a whole field spells (a leading '+' allowed), or nothing.
std::optional<double> parse_number(std::string_view field) {
    if (field.size() > 1 && field.front() == '+') field.remove_prefix(1);
    double value = 0.0;
    const auto [end, error] = std::from_chars(field.data(), field.data() + field.size(), value);
    if (error != std::errc() || end != field.data() + field.size()) return std::nullopt;
    return value;
}

// Lower case, without the leading '/' of CloudCompare's "//X" and the quotes of a CSV writer's
// "x" (Python's csv module, a spreadsheet).
std::string column_name(std::string_view field) {
    if (field.size() >= 2 && (field.front() == '"' || field.front() == '\'') && field.back() == field.front())
        field = field.substr(1, field.size() - 2);
    while (!field.empty() && field.front() == '/') field.remove_prefix(1);
    std::string name(field);
    for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return name;
}

// The columns of x y z and of the normals that a header names, or nothing if it names no x y z.
struct NamedColumns {
    std::array<size_t, 3> position{};
    std::optional<std::array<size_t, 3>> normal;
    std::vector<std::string> ignored;
    size_t count = 0;
};

std::optional<NamedColumns> named_columns(const std::vector<std::string_view>& header) {
    const auto find = [&](std::initializer_list<std::string_view> names) -> std::optional<size_t> {
        for (size_t k = 0; k < header.size(); ++k)
            for (const std::string_view n : names)
                if (column_name(header[k]) == n) return k;
        return std::nullopt;
    };
    const auto x = find({"x"}), y = find({"y"}), z = find({"z"});
    if (!x || !y || !z) return std::nullopt;
    NamedColumns out;
    out.count = header.size();
    out.position = {*x, *y, *z};
    const auto nx = find({"nx", "normal_x", "normalx"}), ny = find({"ny", "normal_y", "normaly"}),
               nz = find({"nz", "normal_z", "normalz"});
    if (nx && ny && nz) out.normal = std::array<size_t, 3>{*nx, *ny, *nz};
    for (size_t k = 0; k < header.size(); ++k) {
        bool used = k == *x || k == *y || k == *z;
        if (out.normal) used = used || k == (*out.normal)[0] || k == (*out.normal)[1] || k == (*out.normal)[2];
        if (!used) out.ignored.emplace_back(header[k]);
    }
    return out;
}

// Unit within this, or zero (unknown): what a file of normals holds; a colour is neither.
constexpr double kUnitTolerance = 0.05;
constexpr double kZeroLength = 1e-12;

}  // namespace

PointTable read_point_table(const std::filesystem::path& path) {
    check_input_file(path);
    const std::string source = path.string();
    std::ifstream in(path, std::ios::binary);
    std::vector<std::array<double, 6>> rows;
    PointTable table;
    size_t columns = 0;  // of the first data line
    Index first_data_line = 0;
    bool first_content = true;
    std::optional<NamedColumns> named;
    std::vector<std::string> tab_header;  // a header line that began with a tab, its names
    Index first_non_unit = 0;    // line of the first normal column triple not of unit length
    bool never_negative = true;  // no component of those columns below zero
    std::string text;
    std::vector<double> values;
    for (Index line = 1; std::getline(in, text); ++line) {
        const std::vector<std::string_view> fields = split_fields(text);
        if (fields.empty()) continue;
        values.assign(fields.size(), 0.0);
        size_t numbers = 0;
        std::string_view bad;
        for (size_t k = 0; k < fields.size(); ++k) {
            const std::optional<double> value = parse_number(fields[k]);
            if (!value) {
                if (bad.empty()) bad = fields[k];
                continue;
            }
            values[k] = *value;
            ++numbers;
        }
        const bool header = first_content && numbers == 0;
        first_content = false;
        if (header) {
            // A CSV writer's unnamed first column (pandas' index: ",x,y,z") is a column too.
            std::vector<std::string_view> names = fields;
            const size_t first = text.find_first_not_of(" \t");
            if (first != std::string::npos && (text[first] == ',' || text[first] == ';'))
                names.insert(names.begin(), kUnnamedColumn);
            named = named_columns(names);
            if (named) table.ignored_columns = named->ignored;
            // A tab first may be an indent or pandas' "\tx\ty\tz" (sep='\t'): the first data line
            // tells, by one field more than the header names.
            if (named && text.front() == '\t') tab_header.assign(names.begin(), names.end());
            continue;
        }
        if (columns == 0 && !tab_header.empty() && fields.size() == named->count + 1) {
            std::vector<std::string_view> names(tab_header.begin(), tab_header.end());
            names.insert(names.begin(), kUnnamedColumn);
            named = named_columns(names);
            table.ignored_columns = named->ignored;
        }
        if (!bad.empty())
            fail("{}: line {}: '{}' is not a number (expected x y z or x y z nx ny nz)", source,
                 line, bad);
        if (named) {
            if (fields.size() != named->count)
                fail("{}: line {}: {} fields, but the header names {}", source, line, fields.size(), named->count);
        } else if (fields.size() != 3 && fields.size() != 6) {
            fail("{}: line {}: {} fields, expected 3 (x y z) or 6 (x y z nx ny nz), or a header line naming the "
                 "columns (x y z, nx ny nz and any others, which are left out)",
                 source, line, fields.size());
        }
        if (columns == 0) {
            columns = fields.size();
            first_data_line = line;
        } else if (fields.size() != columns) {
            fail("{}: line {}: {} fields, but line {} has {}", source, line, fields.size(),
                 first_data_line, columns);
        }
        for (size_t k = 0; k < columns; ++k)
            if (!std::isfinite(values[k]))
                fail("{}: line {}: non-finite value '{}'", source, line, fields[k]);
        if (static_cast<Index>(rows.size()) >= kMaxInputPoints)
            fail("{}: line {}: more than {} points, more than bcid reads", source, line,
                 kMaxInputPoints);
        std::array<double, 6> row{};
        const std::array<size_t, 3> p = named ? named->position : std::array<size_t, 3>{0, 1, 2};
        for (int k = 0; k < 3; ++k) row[static_cast<size_t>(k)] = values[p[static_cast<size_t>(k)]];
        const bool has_normal = named ? named->normal.has_value() : columns == 6;
        if (has_normal) {
            const std::array<size_t, 3> q = named ? *named->normal : std::array<size_t, 3>{3, 4, 5};
            for (int k = 0; k < 3; ++k) row[static_cast<size_t>(k + 3)] = values[q[static_cast<size_t>(k)]];
            const double length = std::hypot(row[3], row[4], row[5]);
            if (!named && length > kZeroLength && std::abs(length - 1.0) > kUnitTolerance && first_non_unit == 0)
                first_non_unit = line;
            never_negative = never_negative && row[3] >= 0.0 && row[4] >= 0.0 && row[5] >= 0.0;
        }
        rows.push_back(row);
        table.lines.push_back(line);
    }
    const bool normals = named ? named->normal.has_value() : columns == 6;
    // Normals of a surface point every way; three columns never negative and not of unit length
    // are colours or intensities.
    if (normals && !named && never_negative && first_non_unit > 0)
        fail("{}: line {}: columns 4 to 6 are never negative and not of unit length: colours (x y z r g b), not "
             "normals (six columns are x y z nx ny nz); give a header line naming the columns, and those that are "
             "not x y z or nx ny nz are left out",
             source, first_non_unit);
    if (in.bad()) fail("{}: read error", source);
    const Index n = static_cast<Index>(rows.size());
    table.positions.resize(n, 3);
    table.normals.resize(normals ? n : 0, 3);
    for (Index i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) {
            table.positions(i, k) = rows[static_cast<size_t>(i)][static_cast<size_t>(k)];
            if (normals)
                table.normals(i, k) = rows[static_cast<size_t>(i)][static_cast<size_t>(k + 3)];
        }
    return table;
}

}  // namespace bcid::mesh::io::detail
