// Strict reading of JSON objects: typed getters that name the file and key path on error,
// and a check that no unknown key was given.
#pragma once

#include <bcid/core/types.hpp>

#include <nlohmann/json.hpp>

#include <optional>
#include <set>
#include <string>
#include <vector>

namespace bcid::app {

/// Reads one JSON object; `where` names it in messages ("scene.json: material").
class JsonReader {
public:
    JsonReader(const nlohmann::json& object, std::string where);

    [[nodiscard]] bool has(const std::string& key) const;
    [[nodiscard]] double number(const std::string& key) const;
    [[nodiscard]] double number(const std::string& key, double fallback) const;
    [[nodiscard]] Index integer(const std::string& key, Index fallback) const;
    [[nodiscard]] bool boolean(const std::string& key, bool fallback) const;
    [[nodiscard]] std::string string(const std::string& key) const;
    [[nodiscard]] std::string string(const std::string& key, const std::string& fallback) const;
    [[nodiscard]] Vec3 vec3(const std::string& key) const;
    [[nodiscard]] Vec3 vec3(const std::string& key, const Vec3& fallback) const;
    [[nodiscard]] std::vector<Index> indices(const std::string& key) const;
    /// An array of [x, y, z] rows of finite numbers, one matrix row each.
    [[nodiscard]] MatX3 vec3_rows(const std::string& key) const;
    [[nodiscard]] JsonReader object(const std::string& key) const;
    /// The raw value of an array member, each element to be read by the caller.
    [[nodiscard]] const nlohmann::json& array(const std::string& key) const;
    /// Where this object is, for messages.
    [[nodiscard]] const std::string& where() const { return m_where; }
    /// Throws bcid::Error naming the first key that no getter asked for.
    void reject_unknown_keys() const;

private:
    const nlohmann::json& get(const std::string& key) const;
    const nlohmann::json& m_object;
    std::string m_where;
    mutable std::set<std::string> m_used;
};

/// Parses the JSON file at `path`; throws bcid::Error naming the file for a missing file, a
/// syntax error (with its position), a number out of range, a file over kMaxJsonFileBytes or
/// nesting deeper than kMaxJsonDepth (bcid/core/input_limits.hpp).
nlohmann::json read_json_file(const std::string& path);

}  // namespace bcid::app
