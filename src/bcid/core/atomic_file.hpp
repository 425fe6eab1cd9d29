// Output files that are never half-written: write to a temporary name beside, flush, rename.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace bcid {

/// Name of the temporary file written for `path` by this process: `.NAME.tmp-PID-N.EXT` in the
/// same directory (hidden, unique per process and call, keeps the extension for writers that
/// choose the format by it; both of `.nii.gz` and other `.X.gz`).
std::filesystem::path temporary_path(const std::filesystem::path& path);

/// Whether `file` is a temporary of `path` (any process, any counter).
bool is_temporary_of(const std::filesystem::path& file, const std::filesystem::path& path);

/// Removes the temporaries of `path` left by processes that no longer run (killed mid-write);
/// returns how many were removed. Temporaries of running processes are kept.
int remove_dead_temporaries(const std::filesystem::path& path);

/// Throws bcid::Error naming `path` unless a file can be written there: its directory exists
/// and `path` is not a directory. Commands check every destination before their work, so that a
/// bad later one (a summary into a missing folder) leaves no earlier output behind.
void check_destination(const std::filesystem::path& path);

/// Calls `write(temporary)` with a fresh temporary name beside `path`, flushes the result to
/// disk (fsync) and renames it onto `path`, so that `path` is either absent, its old content or
/// the complete new one. On any failure the temporary is removed and a bcid::Error naming `path`
/// propagates (missing or unwritable directory, a writer that failed or left no file, disk full).
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path&)>& write);

/// write_atomically for text (or bytes) held in memory; every write is checked (disk full).
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace bcid
