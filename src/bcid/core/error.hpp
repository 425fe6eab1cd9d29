// The library's exception type and internal assertion macro.
#pragma once

#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace bcid {

/// Error at a boundary (I/O, configuration, invalid user input); the message names the input,
/// the index and the value.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Throws bcid::Error with a fmt-formatted message.
template <typename... Args>
[[noreturn]] void fail(fmt::format_string<Args...> format, Args&&... args) {
    throw Error(fmt::format(format, std::forward<Args>(args)...));
}

namespace detail {
[[noreturn]] void assertion_failed(const char* condition, const char* file, int line,
                                   const std::string& message);
}  // namespace detail

}  // namespace bcid

#if !defined(NDEBUG) || defined(BCID_ENABLE_ASSERTS)
/// Internal invariant (index ranges, shapes); active in debug and sanitiser builds.
#define BCID_ASSERT(cond, msg)                                                      \
    do {                                                                            \
        if (!(cond)) ::bcid::detail::assertion_failed(#cond, __FILE__, __LINE__, msg); \
    } while (false)
#else
#define BCID_ASSERT(cond, msg) \
    do {                       \
    } while (false)
#endif
