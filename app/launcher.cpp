// bcid launcher: sets the OpenMP thread limit, then runs the tool (bcid-run, beside it).
//
// CHOLMOD 5.12 runs a memory-clearing loop of its supernodal factorisation on 4 OpenMP threads
// (a compile-time constant); the thread hand-offs cost more than the loop (2.5x slower Newton
// steps on two cores, bench/RESULTS.md). Only OMP_THREAD_LIMIT caps it, and libgomp reads it
// when it is loaded, before main(). This launcher has no dependencies, so it starts in a
// millisecond, sets the limit (unless the user chose one) and executes the real tool.
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <unistd.h>

int main(int, char** argv) {
    if (!std::getenv("OMP_THREAD_LIMIT")) setenv("OMP_THREAD_LIMIT", "1", 1);
    char self[PATH_MAX];
    const ssize_t n = readlink("/proc/self/exe", self, sizeof(self) - 1);
    if (n <= 0) {
        std::fprintf(stderr, "bcid: error: cannot locate the executable: %s\n", std::strerror(errno));
        return 1;
    }
    self[n] = '\0';
    std::string tool(self);
    tool = tool.substr(0, tool.find_last_of('/') + 1) + "bcid-run";
    execv(tool.c_str(), argv);
    std::fprintf(stderr, "bcid: error: cannot run %s: %s\n", tool.c_str(), std::strerror(errno));
    return 1;
}
