// Private helpers of mesh I/O: extension dispatch and input checks.
#pragma once

#include <filesystem>
#include <string>

namespace bcid::mesh::io::detail {

/// Lower-case extension of `path`, with its dot (".vtu"), or "" when there is none.
std::string lower_extension(const std::filesystem::path& path);

/// Throws bcid::Error naming `path` unless it is an existing, readable regular file.
void require_readable_file(const std::filesystem::path& path);

}  // namespace bcid::mesh::io::detail
