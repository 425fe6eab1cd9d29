// Extension dispatch and input checks for mesh I/O.
#include "file_access.hpp"

#include <bcid/core/error.hpp>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <system_error>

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

}  // namespace bcid::mesh::io::detail
