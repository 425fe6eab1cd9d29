// A logger passed into long-running library functions; the library never prints by itself.
#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

namespace bcid {

enum class LogLevel { Debug, Info, Warning };

/// Sink for progress and warnings; an empty function means silence (the default).
using LogSink = std::function<void(LogLevel, std::string_view)>;

/// One iteration of a long solve, as structured data (for progress bars and `--progress json`);
/// the same iteration is also logged as a message.
struct ProgressEvent {
    std::string_view phase;           ///< "newton"
    std::int64_t iteration = 0;       ///< 0 is the state before the first step
    std::int64_t max_iterations = 0;  ///< the cap of this solve
    double residual = 0.0;            ///< equilibrium residual (N)
    double relative_residual = 0.0;   ///< residual / load scale
    double violation = 0.0;           ///< largest constraint violation (m)
    bool converged = false;
};

/// Sink for ProgressEvents; empty: none are made.
using ProgressSink = std::function<void(const ProgressEvent&)>;

/// Lightweight handle around a sink, cheap to copy.
class Logger {
public:
    Logger() = default;
    explicit Logger(LogSink sink, ProgressSink progress = {})
        : m_sink(std::move(sink)), m_progress(std::move(progress)) {}

    /// True when a sink is attached.
    [[nodiscard]] bool enabled() const { return static_cast<bool>(m_sink); }

    template <typename... Args>
    void log(LogLevel level, fmt::format_string<Args...> format, Args&&... args) const {
        if (m_sink) m_sink(level, fmt::format(format, std::forward<Args>(args)...));
    }
    template <typename... Args>
    void info(fmt::format_string<Args...> format, Args&&... args) const {
        log(LogLevel::Info, format, std::forward<Args>(args)...);
    }
    template <typename... Args>
    void debug(fmt::format_string<Args...> format, Args&&... args) const {
        log(LogLevel::Debug, format, std::forward<Args>(args)...);
    }
    template <typename... Args>
    void warn(fmt::format_string<Args...> format, Args&&... args) const {
        log(LogLevel::Warning, format, std::forward<Args>(args)...);
    }

    /// Reports one iteration of a solve to the progress sink (if any).
    void progress(const ProgressEvent& event) const {
        if (m_progress) m_progress(event);
    }

private:
    LogSink m_sink;
    ProgressSink m_progress;
};

}  // namespace bcid
