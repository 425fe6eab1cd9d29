// A logger passed into long-running library functions; the library never prints by itself.
#pragma once

#include <fmt/format.h>

#include <functional>
#include <string>
#include <string_view>

namespace bcid {

enum class LogLevel { Debug, Info, Warning };

/// Sink for progress and warnings; an empty function means silence (the default).
using LogSink = std::function<void(LogLevel, std::string_view)>;

/// Lightweight handle around a sink, cheap to copy.
class Logger {
public:
    Logger() = default;
    explicit Logger(LogSink sink) : m_sink(std::move(sink)) {}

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

private:
    LogSink m_sink;
};

}  // namespace bcid
