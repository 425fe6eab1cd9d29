// Extension dispatch, input checks and write-then-rename output for mesh I/O.
#include "file_access.hpp"

#include <bcid/core/error.hpp>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <fstream>
#include <system_error>

#include <unistd.h>

namespace bcid::mesh::io::detail {

namespace fs = std::filesystem;

std::string lower_extension(const fs::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

void require_readable_file(const fs::path& path) {
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);
    if (!fs::exists(status)) fail("{}: no such file", path.string());
    if (!fs::is_regular_file(status)) fail("{}: not a regular file", path.string());
    if (!std::ifstream(path, std::ios::binary).is_open())
        fail("{}: cannot open the file for reading", path.string());
}

namespace {

// A name no other writer (thread or process) uses at the same time: pid plus a counter.
fs::path temporary_name(const fs::path& path) {
    static std::atomic<unsigned> counter{0};
    return path.parent_path() / fmt::format(".{}.tmp{}-{}{}", path.stem().string(), ::getpid(),
                                            counter++, path.extension().string());
}

}  // namespace

void write_atomically(const fs::path& path, const std::function<void(const fs::path&)>& write) {
    const fs::path directory = path.parent_path().empty() ? fs::path(".") : path.parent_path();
    std::error_code ec;
    if (!fs::is_directory(directory, ec))
        fail("{}: cannot write, directory '{}' does not exist", path.string(), directory.string());
    if (fs::is_directory(path, ec)) fail("{}: cannot write, it is a directory", path.string());

    const fs::path temporary = temporary_name(path);
    if (!std::ofstream(temporary, std::ios::binary).is_open())
        fail("{}: cannot write, directory '{}' is not writable", path.string(), directory.string());
    try {
        write(temporary);
        if (!fs::exists(temporary, ec) || fs::file_size(temporary, ec) == 0)
            fail("{}: the writer produced no output", path.string());
        fs::rename(temporary, path, ec);
        if (ec) fail("{}: cannot replace the file ({})", path.string(), ec.message());
    } catch (...) {
        fs::remove(temporary, ec);
        throw;
    }
}

}  // namespace bcid::mesh::io::detail
