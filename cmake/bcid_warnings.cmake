# bcid::warnings: an INTERFACE target carrying the project's warning flags (linked PRIVATE).
add_library(bcid_warnings INTERFACE)
add_library(bcid::warnings ALIAS bcid_warnings)
target_compile_options(bcid_warnings INTERFACE
    $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow=local -Wnon-virtual-dtor>)
if(BCID_WARNINGS_AS_ERRORS)
    target_compile_options(bcid_warnings INTERFACE $<$<CXX_COMPILER_ID:GNU,Clang>:-Werror>)
endif()
if(BCID_SANITIZE)
    target_compile_options(bcid_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
    target_link_options(bcid_warnings INTERFACE -fsanitize=address,undefined)
endif()
