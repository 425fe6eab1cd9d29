// Assertion failure reporting.
#include <bcid/core/error.hpp>

namespace bcid::detail {

void assertion_failed(const char* condition, const char* file, int line,
                      const std::string& message) {
    throw std::logic_error(
        fmt::format("internal error: assertion '{}' failed at {}:{}: {}", condition, file, line,
                    message));
}

}  // namespace bcid::detail
