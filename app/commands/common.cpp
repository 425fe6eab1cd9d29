// Logging, JSON writing and the thread count for the commands.
#include "commands/common.hpp"

#include <bcid/config.hpp>
#include <bcid/core/atomic_file.hpp>
#include <bcid/core/build_info.hpp>
#include <bcid/core/error.hpp>

#include <spdlog/cfg/env.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <string_view>
#include <system_error>
#include <vector>

namespace bcid::app {

namespace {

ProgressFormat g_progress_format = ProgressFormat::Text;

// Seconds since the tool started (the first call: main, before parsing).
double elapsed_seconds() {
    static const auto start = std::chrono::steady_clock::now();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

const char* level_name(LogLevel level) {
    switch (level) {
        case LogLevel::Debug: return "debug";
        case LogLevel::Info: return "info";
        case LogLevel::Warning: return "warning";
    }
    return "info";
}

void print_json_line(nlohmann::json line) {
    line["elapsed_s"] = elapsed_seconds();
    const std::string text = line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    std::fprintf(stderr, "%s\n", text.c_str());
}

}  // namespace

void set_progress_format(ProgressFormat format) {
    g_progress_format = format;
    (void)elapsed_seconds();
}

Logger make_stderr_logger(bool quiet) {
    if (quiet) return Logger{};
    if (g_progress_format == ProgressFormat::Json) {
        const bool debug = std::getenv("SPDLOG_LEVEL") != nullptr &&
                           std::string_view(std::getenv("SPDLOG_LEVEL")) == "debug";
        return Logger(
            [debug](LogLevel level, std::string_view message) {
                if (level == LogLevel::Debug && !debug) return;
                print_json_line({{"level", level_name(level)}, {"message", message}});
            },
            [](const ProgressEvent& e) {
                print_json_line({{"event", e.phase},
                                 {"iteration", e.iteration},
                                 {"max_iterations", e.max_iterations},
                                 {"residual_N", e.residual},
                                 {"relative_residual", e.relative_residual},
                                 {"violation_m", e.violation},
                                 {"converged", e.converged}});
            });
    }
    auto logger = spdlog::get("bcid");
    if (!logger) {
        logger = spdlog::stderr_color_mt("bcid");
        logger->set_pattern("%v");  // the elapsed time and level are formatted below
        spdlog::cfg::load_env_levels();  // SPDLOG_LEVEL=debug shows the solvers' details
    }
    return Logger([logger](LogLevel level, std::string_view message) {
        const spdlog::level::level_enum l = level == LogLevel::Debug   ? spdlog::level::debug
                                            : level == LogLevel::Info ? spdlog::level::info
                                                                       : spdlog::level::warn;
        if (!logger->should_log(l)) return;
        logger->log(l, "[+{:.3f} s] {} {}", elapsed_seconds(), level_name(level), message);
    });
}

void print_error(const std::string& message) {
    if (g_progress_format == ProgressFormat::Json) {
        print_json_line({{"level", "error"}, {"message", message}});
        return;
    }
    std::fprintf(stderr, "bcid: error: %s\n", message.c_str());
}

int exit_after_error(const std::exception& e) {
    if (dynamic_cast<const Error*>(&e))
        print_error(e.what());
    else if (dynamic_cast<const std::bad_alloc*>(&e))
        print_error("out of memory: the input asks for more memory than this machine has");
    else
        print_error(fmt::format("unexpected failure: {}", e.what()));
    return kExitError;
}

void write_json(const std::filesystem::path& path, const nlohmann::json& json) {
    // A path that is not UTF-8 (any byte string is a valid Linux name) is written with U+FFFD
    // in place of its bad bytes rather than failing a finished run.
    write_file_atomically(
        path, json.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

nlohmann::json material_json(const fem::Material& material) {
    return {{"law", fem::to_string(material.law)},
            {"young_modulus_Pa", material.young_modulus},
            {"poisson_ratio", material.poisson_ratio},
            {"density_kg_m3", material.density}};
}

double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

nlohmann::json command_summary(const char* command) {
    nlohmann::json j;
    j["bcid_version"] = config::kVersion;
    j["run"] = run_json();
    j["command"] = command;
    return j;
}

void finish_summary(nlohmann::json& j, const std::optional<std::string>& path, Clock::time_point start) {
    j["threads"] = thread_count();
    j["wall_time_s"] = seconds_since(start);
    if (path) write_json(*path, j);
}

namespace {
std::vector<std::string>& command_line() {
    static std::vector<std::string> args;
    return args;
}
}  // namespace

void set_command_line(int argc, const char* const* argv) {
    command_line().assign(argv, argv + argc);
}

nlohmann::json run_json() {
    const BuildInfo& info = build_info();
    nlohmann::json backends = nlohmann::json::array();
    for (const Backend& b : info.backends)
        backends.push_back({{"role", b.role}, {"name", b.name}, {"version", b.version},
                            {"licence", b.licence}, {"copyleft", b.copyleft}});
    std::error_code ec;
    const std::filesystem::path cwd = std::filesystem::current_path(ec);
    return {{"bcid_version", info.version},
            {"licence", info.licence},
            {"backends", backends},
            {"command_line", command_line()},
            {"working_directory", ec ? std::string() : cwd.string()},
            {"threads", thread_count()}};
}

int thread_count() {
    return static_cast<int>(
        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

}  // namespace bcid::app
