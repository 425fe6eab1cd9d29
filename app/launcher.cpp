// bcid launcher: sets the OpenMP thread limit, then runs the tool (bcid-run, beside it).
//
// CHOLMOD 5.12 runs a memory-clearing loop of its supernodal factorisation on 4 OpenMP threads
// (a compile-time constant); the thread hand-offs cost more than the loop (2.5x slower Newton
// steps on two cores, bench/RESULTS.md). Only OMP_THREAD_LIMIT caps it, and libgomp reads it
// when it is loaded, before main(). This launcher has no dependencies, so it starts in a
// millisecond, sets the limit (unless the user chose one) and executes the real tool.
//
// It sets OPENBLAS_NUM_THREADS to 1 as well (unless set): bcid's threads are its own.
//
// It also sets glibc's malloc tunables (unless GLIBC_TUNABLES is set): page faults cost about
// 5 us each on the VMs measured, and a Newton loop that allocates and frees a factorisation's
// worth of memory per iteration pays them again each time glibc returns the memory to the
// system. Transparent huge pages for the heap (where the kernel offers them by madvise), no
// trimming of the heap and mmap only above 32 MiB: scenario 1 from 0.18 to 0.14 s end to end
// (bench/RESULTS.md, Performance).
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <unistd.h>

int main(int, char** argv) {
    if (!std::getenv("OMP_THREAD_LIMIT")) setenv("OMP_THREAD_LIMIT", "1", 1);
    // OpenBLAS's pthreads build starts a pool of its own threads when it is loaded; bcid keeps
    // it at one (linalg/blas_threads.hpp), so the pool would only wait.
    if (!std::getenv("OPENBLAS_NUM_THREADS")) setenv("OPENBLAS_NUM_THREADS", "1", 1);
    if (!std::getenv("GLIBC_TUNABLES"))
        setenv("GLIBC_TUNABLES",
               "glibc.malloc.hugetlb=1:glibc.malloc.trim_threshold=1073741824:glibc.malloc.mmap_threshold=33554432",
               1);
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
