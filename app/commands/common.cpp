// Logging, output directories and JSON writing for the commands.
#include "commands/common.hpp"

#include <bcid/core/error.hpp>

#include <spdlog/cfg/env.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <fstream>

namespace bcid::app {

Logger make_stderr_logger(bool quiet) {
    if (quiet) return Logger{};
    auto logger = spdlog::get("bcid");
    if (!logger) {
        logger = spdlog::stderr_color_mt("bcid");
        logger->set_pattern("[%T.%e] %^%l%$ %v");
        spdlog::cfg::load_env_levels();  // SPDLOG_LEVEL=debug shows the solvers' details
    }
    return Logger([logger](LogLevel level, std::string_view message) {
        switch (level) {
            case LogLevel::Debug: logger->debug("{}", message); break;
            case LogLevel::Info: logger->info("{}", message); break;
            case LogLevel::Warning: logger->warn("{}", message); break;
        }
    });
}

void print_error(const std::string& message) {
    std::fprintf(stderr, "bcid: error: %s\n", message.c_str());
}

void prepare_output_dir(const std::filesystem::path& dir) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec || !std::filesystem::is_directory(dir))
        fail("{}: cannot create the output directory ({})", dir.string(), ec.message());
}

void write_json(const std::filesystem::path& path, const nlohmann::json& json) {
    const std::filesystem::path tmp = path.string() + ".tmp";
    {
        std::ofstream out(tmp);
        if (!out) fail("{}: cannot write the file", path.string());
        out << json.dump(2) << "\n";
        if (!out) fail("{}: write failed", path.string());
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) fail("{}: cannot move the written file into place ({})", path.string(), ec.message());
}

void remove_stale(const std::filesystem::path& dir, std::initializer_list<const char*> names) {
    for (const char* name : names) {
        std::error_code ec;
        std::filesystem::remove(dir / name, ec);
    }
}

}  // namespace bcid::app
