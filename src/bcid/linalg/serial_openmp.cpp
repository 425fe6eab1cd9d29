// OpenMP parallel regions run inline where OpenMP may use one thread only (target
// bcid::serial_openmp, linked into the bcid tool, the tests and the benchmarks; opt-in for other
// programs, see serial_openmp.hpp).
//
// CHOLMOD 5.12's supernodal factorisation opens an OpenMP parallel region for each supernode
// (clearing and scattering loops, with an `if` clause that makes most of them one thread). With
// one thread (OMP_THREAD_LIMIT=1, which the bcid launcher sets) libgomp still builds a team for
// each and ends it with a futex wake-up system call: about a hundred per factorisation of the
// paper's beam, 9 % of its direct solve and of its registration on the VMs measured
// (bench/RESULTS.md, Performance). This definition of GOMP_parallel, the entry point GCC emits
// for `#pragma omp parallel`, takes precedence over libgomp's for the shared libraries of the
// executable it is linked into. Where the region can have one thread only (the thread limit is
// 1), it calls the region's body on the calling thread: an OpenMP region of one thread, whose
// worksharing constructs libgomp runs as orphaned ones (each iteration once, in order, on that
// thread), so the arithmetic and the results are the same.
// Every other region goes to libgomp's GOMP_parallel unchanged.
#include <bcid/linalg/serial_openmp.hpp>

#include <atomic>

#include <dlfcn.h>

namespace {

std::atomic<long> g_inline_regions{0};
std::atomic<long> g_forwarded_regions{0};

using RegionBody = void (*)(void*);
using GompParallel = void (*)(RegionBody, void*, unsigned, unsigned);

// True when libgomp is loaded with a thread limit of one (read once: libgomp reads
// OMP_THREAD_LIMIT when it is loaded, and it does not change afterwards).
bool single_threaded() {
    static const bool one = [] {
        using Limit = int (*)();
        const auto limit = reinterpret_cast<Limit>(dlsym(RTLD_DEFAULT, "omp_get_thread_limit"));
        return limit != nullptr && limit() == 1;
    }();
    return one;
}

}  // namespace

extern "C" void GOMP_parallel(RegionBody body, void* data, unsigned num_threads, unsigned flags) {
    if (single_threaded()) {
        g_inline_regions.fetch_add(1, std::memory_order_relaxed);
        body(data);
        return;
    }
    static const auto libgomp = reinterpret_cast<GompParallel>(dlsym(RTLD_NEXT, "GOMP_parallel"));
    g_forwarded_regions.fetch_add(1, std::memory_order_relaxed);
    libgomp(body, data, num_threads, flags);
}

namespace bcid::linalg {

SerialOpenmpCounts serial_openmp_counts() {
    return {g_inline_regions.load(std::memory_order_relaxed), g_forwarded_regions.load(std::memory_order_relaxed)};
}

}  // namespace bcid::linalg
