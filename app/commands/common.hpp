// Shared pieces of the commands: logging to stderr, output files, exit codes.
#pragma once

#include <bcid/core/log.hpp>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace bcid::app {

/// Exit codes of the bcid tool.
enum ExitCode : int {
    kExitOk = 0,
    kExitError = 1,         ///< bad input or arguments: nothing was written but an error
    kExitNotConverged = 2,  ///< a solve did not converge: summary.json says so, no result files
};

/// A Logger that prints progress to stderr through spdlog (silent when quiet).
Logger make_stderr_logger(bool quiet);

/// Prints an error line to stderr (always, even with --quiet).
void print_error(const std::string& message);

/// Creates the output directory (and parents); throws bcid::Error naming it on failure.
void prepare_output_dir(const std::filesystem::path& dir);

/// Writes `json` (indented) to `path` through a temporary file and a rename.
void write_json(const std::filesystem::path& path, const nlohmann::json& json);

/// Removes result files from an earlier run so that a failed run leaves none behind.
void remove_stale(const std::filesystem::path& dir, std::initializer_list<const char*> names);

}  // namespace bcid::app
