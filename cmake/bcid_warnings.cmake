# bcid::warnings: an INTERFACE target carrying the project's warning flags (linked PRIVATE).
add_library(bcid_warnings INTERFACE)
add_library(bcid::warnings ALIAS bcid_warnings)
target_compile_options(bcid_warnings INTERFACE
    $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wnon-virtual-dtor>
    $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local>)
if(BCID_WARNINGS_AS_ERRORS)
    target_compile_options(bcid_warnings INTERFACE $<$<CXX_COMPILER_ID:GNU,Clang>:-Werror>)
endif()
# Sanitiser builds (scripts/run-sanitizers.sh): undefined behaviour aborts instead of printing
# and going on, so that a test or fuzz run fails on it; BCID_ASSERT is active.
if(BCID_SANITIZE)
    target_compile_options(bcid_warnings INTERFACE -fsanitize=address,undefined
                           -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
    target_compile_definitions(bcid_warnings INTERFACE BCID_ENABLE_ASSERTS)
    target_link_options(bcid_warnings INTERFACE -fsanitize=address,undefined)
endif()
# Fuzzers (fuzz/): everything they reach is built with libFuzzer's coverage instrumentation.
if(BCID_BUILD_FUZZERS)
    target_compile_options(bcid_warnings INTERFACE -fsanitize=fuzzer-no-link)
endif()
