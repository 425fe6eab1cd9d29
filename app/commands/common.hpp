// Shared pieces of the commands: logging to stderr, output files, exit codes.
#pragma once

#include <bcid/core/log.hpp>
#include <bcid/core/types.hpp>
#include <bcid/fem/material.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>

namespace bcid::app {

/// Exit codes of the bcid tool.
enum ExitCode : int {
    kExitOk = 0,
    kExitError = 1,         ///< bad input or arguments: nothing was written but an error
    kExitNotConverged = 2,  ///< a solve did not converge: summary.json says so, no result files
};

/// How progress goes to stderr: lines for people (elapsed time, level, message) or JSON lines
/// for scripts (one object per message and per solver iteration; `--progress json`).
enum class ProgressFormat { Text, Json };

/// Sets the format of every stderr logger and error line made after it (main, from --progress).
void set_progress_format(ProgressFormat format);

/// A Logger that prints progress to stderr (silent when quiet): through spdlog as
/// "[+1.234 s] info message", or as JSON lines.
Logger make_stderr_logger(bool quiet);

/// Prints an error line to stderr (always, even with --quiet).
void print_error(const std::string& message);

/// Prints the error that ended a command (a bcid::Error as it is, out of memory and any other
/// exception said so) and returns kExitError.
int exit_after_error(const std::exception& e);

/// Writes `json` (indented) to `path` atomically (a temporary beside it, flushed, renamed).
void write_json(const std::filesystem::path& path, const nlohmann::json& json);

/// The number of threads the library's parallel loops may use (TBB, set by --threads).
int thread_count();

/// Remembers the command line for run_json (main calls it once, before any command runs).
void set_command_line(int argc, const char* const* argv);

/// What every summary.json records of the run itself: bcid's version, the build's licence and
/// back-ends, the command line, the working directory and the thread count.
nlohmann::json run_json();

/// A vector as summary.json records it: [x, y, z].
inline nlohmann::json vec_json(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

/// The material as summary.json records it: law, young_modulus_Pa, poisson_ratio, density_kg_m3.
nlohmann::json material_json(const fem::Material& material);

using Clock = std::chrono::steady_clock;

/// Seconds from `start` to now.
double seconds_since(Clock::time_point start);

/// The run record that the summary of a one-file command (surface, warp, export, ...) starts
/// with: version, run, command.
nlohmann::json command_summary(const char* command);

/// Adds threads and wall time to `j` and writes it to `path` if given.
void finish_summary(nlohmann::json& j, const std::optional<std::string>& path, Clock::time_point start);

}  // namespace bcid::app
