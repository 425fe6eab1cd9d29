# Sourced by run-sanitizers.sh and run-fuzzers.sh: sanitizer options for build-san/ binaries.
# Leaks are errors except those lsan.supp lists (inside third-party libraries, see there).
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=1:detect_stack_use_after_return=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$here/lsan.supp:print_suppressions=0"
export OMP_THREAD_LIMIT=1
export OPENBLAS_NUM_THREADS=1
