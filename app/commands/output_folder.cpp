// The output directory of one command run: what earlier bcid runs left there goes first.
#include "commands/output_folder.hpp"

#include "commands/common.hpp"

#include <bcid/config.hpp>
#include <bcid/core/atomic_file.hpp>
#include <bcid/core/error.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <system_error>

namespace bcid::app {

namespace fs = std::filesystem;

namespace {

constexpr const char* kSummaryName = "summary.json";

// A name the manifest may hold: a plain file name in the directory, nothing that climbs out.
bool is_plain_name(const std::string& name) {
    return !name.empty() && name != "." && name != ".." && name != kManifestName &&
           name.find('/') == std::string::npos && name.find('\0') == std::string::npos;
}

// The names an earlier run recorded; an unreadable or foreign manifest records nothing.
std::vector<std::string> read_manifest(const fs::path& dir) {
    std::ifstream in(dir / kManifestName);
    if (!in) return {};
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    std::vector<std::string> names;
    if (!j.is_object() || !j.contains("files") || !j["files"].is_array()) return names;
    for (const auto& f : j["files"])
        if (f.is_string() && is_plain_name(f.get<std::string>()))
            names.push_back(f.get<std::string>());
    return names;
}

void write_manifest(const fs::path& dir, const std::vector<std::string>& names) {
    write_json(dir / kManifestName,
               {{"written_by", fmt::format("bcid {}", config::kVersion)}, {"files", names}});
}

void append_unique(std::vector<std::string>& list, const std::string& name) {
    if (std::find(list.begin(), list.end(), name) == list.end()) list.push_back(name);
}

fs::path canonical_or_same(const fs::path& p) {
    std::error_code ec;
    const fs::path c = fs::weakly_canonical(p, ec);
    return ec ? p : c;
}

}  // namespace

OutputFolder::OutputFolder(fs::path dir, std::vector<std::string> outputs)
    : m_dir(std::move(dir)), m_outputs(std::move(outputs)) {}

void OutputFolder::protect(const fs::path& input) {
    m_protected.push_back(canonical_or_same(input));
}

bool OutputFolder::is_protected(const fs::path& file) const {
    const fs::path c = canonical_or_same(file);
    return std::find(m_protected.begin(), m_protected.end(), c) != m_protected.end();
}

std::vector<std::string> OutputFolder::remove_earlier_outputs(bool strict) const {
    // summary.json first: once it is gone nothing here passes for a finished run.
    std::vector<std::string> names{kSummaryName};
    for (const auto& name : read_manifest(m_dir)) append_unique(names, name);
    for (const auto& name : m_outputs) append_unique(names, name);
    std::vector<std::string> kept;
    for (const auto& name : names) {
        const fs::path file = m_dir / name;
        remove_dead_temporaries(file);
        std::error_code ec;
        const fs::file_status status = fs::symlink_status(file, ec);
        if (!fs::exists(status)) continue;
        if (is_protected(file)) {
            kept.push_back(name);
            continue;
        }
        if (fs::is_directory(status)) continue;  // not bcid's; writing there will say so
        fs::remove(file, ec);
        if (ec && strict)
            fail("{}: cannot remove the output of an earlier run ({})", file.string(),
                 ec.message());
    }
    return kept;
}

void OutputFolder::begin() {
    std::error_code ec;
    fs::create_directories(m_dir, ec);
    if (ec || !fs::is_directory(m_dir))
        fail("{}: cannot create the output directory ({})", m_dir.string(),
             ec ? ec.message() : "a file of that name exists");
    std::vector<std::string> recorded = remove_earlier_outputs(true);
    for (const auto& name : m_outputs) append_unique(recorded, name);
    write_manifest(m_dir, recorded);
}

void OutputFolder::clear_after_failure() noexcept {
    try {
        std::error_code ec;
        if (!fs::is_directory(m_dir, ec)) return;
        const std::vector<std::string> kept = remove_earlier_outputs(false);
        if (kept.empty())
            fs::remove(m_dir / kManifestName, ec);
        else
            write_manifest(m_dir, kept);
    } catch (...) {
        // The run already fails with its own error; a leftover here is removed by the next run.
    }
}

fs::path OutputFolder::path(const std::string& name) const {
    BCID_ASSERT(std::find(m_outputs.begin(), m_outputs.end(), name) != m_outputs.end(),
                "output name not declared");
    return m_dir / name;
}

}  // namespace bcid::app
