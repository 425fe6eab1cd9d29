// Parsing text point tables line by line (std::from_chars: locale independent, exact).
#include "point_table.hpp"

#include "input_guard.hpp"

#include <bcid/core/error.hpp>
#include <bcid/core/input_limits.hpp>

#include <array>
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
    std::string text;
    for (Index line = 1; std::getline(in, text); ++line) {
        const std::vector<std::string_view> fields = split_fields(text);
        if (fields.empty()) continue;
        std::array<double, 6> row{};
        size_t numbers = 0;
        std::string_view bad;
        for (size_t k = 0; k < fields.size(); ++k) {
            const std::optional<double> value = parse_number(fields[k]);
            if (!value) {
                if (bad.empty()) bad = fields[k];
                continue;
            }
            if (k < row.size()) row[k] = *value;
            ++numbers;
        }
        const bool header = first_content && numbers == 0;
        first_content = false;
        if (header) continue;
        if (!bad.empty())
            fail("{}: line {}: '{}' is not a number (expected x y z or x y z nx ny nz)", source,
                 line, bad);
        if (fields.size() != 3 && fields.size() != 6)
            fail("{}: line {}: {} fields, expected 3 (x y z) or 6 (x y z nx ny nz)", source, line,
                 fields.size());
        if (columns == 0) {
            columns = fields.size();
            first_data_line = line;
        } else if (fields.size() != columns) {
            fail("{}: line {}: {} fields, but line {} has {}", source, line, fields.size(),
                 first_data_line, columns);
        }
        for (size_t k = 0; k < columns; ++k)
            if (!std::isfinite(row[k]))
                fail("{}: line {}: non-finite value '{}'", source, line, fields[k]);
        if (static_cast<Index>(rows.size()) >= kMaxInputPoints)
            fail("{}: line {}: more than {} points, more than bcid reads", source, line,
                 kMaxInputPoints);
        rows.push_back(row);
        table.lines.push_back(line);
    }
    if (in.bad()) fail("{}: read error", source);
    const Index n = static_cast<Index>(rows.size());
    table.positions.resize(n, 3);
    table.normals.resize(columns == 6 ? n : 0, 3);
    for (Index i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) {
            table.positions(i, k) = rows[static_cast<size_t>(i)][static_cast<size_t>(k)];
            if (columns == 6)
                table.normals(i, k) = rows[static_cast<size_t>(i)][static_cast<size_t>(k + 3)];
        }
    return table;
}

}  // namespace bcid::mesh::io::detail
