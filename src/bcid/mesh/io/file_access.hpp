// Private helpers of mesh I/O: extension dispatch, input checks and write-then-rename output.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace bcid::mesh::io::detail {

/// Lower-case extension of `path`, with its dot (".vtu"), or "" when there is none.
std::string lower_extension(const std::filesystem::path& path);

/// Throws bcid::Error naming `path` unless it is an existing, readable regular file.
void require_readable_file(const std::filesystem::path& path);

/// Calls `write(temporary)` with a fresh file name in the directory of `path` that keeps its
/// extension, then renames the result to `path`; on failure the temporary file is removed and
/// the error propagates. Throws bcid::Error naming `path` if the directory is missing or not
/// writable, or if `write` left no file.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path&)>& write);

}  // namespace bcid::mesh::io::detail
