// Strict JSON object reading with messages that name the file and key.
#include "config/json_reader.hpp"

#include <bcid/core/error.hpp>
#include <bcid/core/input_limits.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

namespace bcid::app {

JsonReader::JsonReader(const nlohmann::json& object, std::string where)
    : m_object(object), m_where(std::move(where)) {
    if (!m_object.is_object()) fail("{}: expected a JSON object, got {}", m_where, m_object.type_name());
}

bool JsonReader::has(const std::string& key) const {
    m_used.insert(key);
    return m_object.contains(key);
}

const nlohmann::json& JsonReader::get(const std::string& key) const {
    m_used.insert(key);
    const auto it = m_object.find(key);
    if (it == m_object.end()) fail("{}: missing key '{}'", m_where, key);
    return *it;
}

double JsonReader::number(const std::string& key) const {
    const auto& v = get(key);
    if (!v.is_number()) fail("{}: '{}' must be a number, got {}", m_where, key, v.dump());
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail("{}: '{}' must be finite", m_where, key);
    return d;
}

double JsonReader::number(const std::string& key, double fallback) const {
    return has(key) ? number(key) : fallback;
}

namespace {

// An integer that fits Index: nlohmann keeps integers past INT64_MAX as unsigned.
bool is_index(const nlohmann::json& v) {
    return v.is_number_integer() &&
           !(v.is_number_unsigned() &&
             v.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<Index>::max()));
}

}  // namespace

Index JsonReader::integer(const std::string& key, Index fallback) const {
    if (!has(key)) return fallback;
    const auto& v = get(key);
    if (!is_index(v)) fail("{}: '{}' must be an integer, got {}", m_where, key, v.dump());
    return v.get<Index>();
}

bool JsonReader::boolean(const std::string& key, bool fallback) const {
    if (!has(key)) return fallback;
    const auto& v = get(key);
    if (!v.is_boolean()) fail("{}: '{}' must be true or false, got {}", m_where, key, v.dump());
    return v.get<bool>();
}

std::string JsonReader::string(const std::string& key) const {
    const auto& v = get(key);
    if (!v.is_string()) fail("{}: '{}' must be a string, got {}", m_where, key, v.dump());
    return v.get<std::string>();
}

std::string JsonReader::string(const std::string& key, const std::string& fallback) const {
    return has(key) ? string(key) : fallback;
}

Vec3 JsonReader::vec3(const std::string& key) const {
    const auto& v = get(key);
    if (!v.is_array() || v.size() != 3)
        fail("{}: '{}' must be an array of 3 numbers, got {}", m_where, key, v.dump());
    Vec3 out;
    for (int i = 0; i < 3; ++i) {
        if (!v[static_cast<size_t>(i)].is_number())
            fail("{}: '{}' must be an array of 3 numbers, got {}", m_where, key, v.dump());
        out[i] = v[static_cast<size_t>(i)].get<double>();
        if (!std::isfinite(out[i])) fail("{}: '{}' must be finite", m_where, key);
    }
    return out;
}

Vec3 JsonReader::vec3(const std::string& key, const Vec3& fallback) const {
    return has(key) ? vec3(key) : fallback;
}

std::vector<Index> JsonReader::indices(const std::string& key) const {
    const auto& v = get(key);
    if (!v.is_array()) fail("{}: '{}' must be an array of node indices", m_where, key);
    std::vector<Index> out;
    for (const auto& e : v) {
        if (!is_index(e)) fail("{}: '{}' must hold integers, got {}", m_where, key, e.dump());
        out.push_back(e.get<Index>());
    }
    return out;
}

MatX3 JsonReader::vec3_rows(const std::string& key) const {
    const auto& v = get(key);
    if (!v.is_array()) fail("{}: '{}' must be an array of [x, y, z] rows", m_where, key);
    MatX3 out(static_cast<Index>(v.size()), 3);
    for (size_t r = 0; r < v.size(); ++r) {
        const auto& row = v[r];
        if (!row.is_array() || row.size() != 3)
            fail("{}: '{}'[{}] must be an array of 3 numbers, got {}", m_where, key, r, row.dump());
        for (int i = 0; i < 3; ++i) {
            if (!row[static_cast<size_t>(i)].is_number())
                fail("{}: '{}'[{}] must be an array of 3 numbers, got {}", m_where, key, r, row.dump());
            out(static_cast<Index>(r), i) = row[static_cast<size_t>(i)].get<double>();
            if (!std::isfinite(out(static_cast<Index>(r), i))) fail("{}: '{}'[{}] must be finite", m_where, key, r);
        }
    }
    return out;
}

JsonReader JsonReader::object(const std::string& key) const {
    return JsonReader(get(key), m_where + ": " + key);
}

const nlohmann::json& JsonReader::array(const std::string& key) const {
    const auto& v = get(key);
    if (!v.is_array()) fail("{}: '{}' must be an array, got {}", m_where, key, v.type_name());
    return v;
}

void JsonReader::reject_unknown_keys() const {
    for (const auto& item : m_object.items()) {
        if (m_used.count(item.key())) continue;
        std::string known;
        for (const auto& k : m_used) known += (known.empty() ? "" : ", ") + k;
        fail("{}: unknown key '{}' (known keys here: {})", m_where, item.key(), known);
    }
}

nlohmann::json read_json_file(const std::string& path) {
    std::ifstream in(path);
    if (!in) fail("{}: cannot open the file (missing or unreadable)", path);
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (!ec && size > kMaxJsonFileBytes)
        fail("{}: the file is {} bytes, larger than a configuration may be ({} MiB)", path, size,
             kMaxJsonFileBytes >> 20);
    // The parser itself does not recurse, but the depth is refused before a deep value is built.
    const nlohmann::json::parser_callback_t limit_depth =
        [&path](int depth, nlohmann::json::parse_event_t event, nlohmann::json&) {
            if ((event == nlohmann::json::parse_event_t::object_start ||
                 event == nlohmann::json::parse_event_t::array_start) &&
                depth >= kMaxJsonDepth)
                fail("{}: invalid JSON: arrays and objects nested deeper than {}", path,
                     kMaxJsonDepth);
            return true;
        };
    try {
        // Comments (// and /* */) are allowed: annotated configurations are what users keep.
        return nlohmann::json::parse(in, limit_depth, /*allow_exceptions=*/true, /*ignore_comments=*/true);
    } catch (const nlohmann::json::exception& e) {  // syntax, number overflow
        fail("{}: invalid JSON: {}", path, e.what());
    } catch (const std::bad_alloc&) {
        fail("{}: invalid JSON: out of memory", path);
    }
}

}  // namespace bcid::app
