// OpenBLAS found through the dynamic loader and kept on one thread of its own.
#include <bcid/linalg/blas_threads.hpp>

#include <dlfcn.h>

namespace bcid::linalg {

namespace {

// OpenBLAS's entry points, from the process's global scope (an executable linked with it) or,
// for a module loaded with local symbols (Python's), from the loaded libopenblas.so.0.
void* openblas_symbol(const char* name) {
    if (void* f = dlsym(RTLD_DEFAULT, name)) return f;
    for (const char* library : {"libopenblas.so.0", "libblas.so.3"}) {
        if (void* handle = dlopen(library, RTLD_LAZY | RTLD_NOLOAD)) {
            void* f = dlsym(handle, name);
            dlclose(handle);
            if (f) return f;
        }
    }
    return nullptr;
}

BlasInfo find_and_pin() {
    BlasInfo info;
    using GetInt = int (*)();
    using GetConfig = char* (*)();
    using SetThreads = void (*)(int);
    const auto get_parallel = reinterpret_cast<GetInt>(openblas_symbol("openblas_get_parallel"));
    const auto get_config = reinterpret_cast<GetConfig>(openblas_symbol("openblas_get_config"));
    const auto get_core = reinterpret_cast<GetConfig>(openblas_symbol("openblas_get_corename"));
    if (!get_parallel) return info;
    if (get_config) info.config = get_config();
    if (get_core) info.core = get_core();
    // 0: no threads, 1: its own pthreads pool; 2: OpenMP, and anything newer is taken as that
    // (kept at one thread, but not split: only the pthreads build was measured to be safe to call
    // from several threads, parallel_blas.cpp).
    switch (get_parallel()) {
    case 0: info.threading = BlasThreading::Sequential; break;
    case 1: info.threading = BlasThreading::Pthreads; break;
    default: info.threading = BlasThreading::Openmp; break;
    }
    if (info.threading != BlasThreading::Sequential)
        if (const auto set_threads = reinterpret_cast<SetThreads>(openblas_symbol("openblas_set_num_threads")))
            set_threads(1);
    return info;
}

}  // namespace

const BlasInfo& blas_info_with_one_blas_thread() {
    static const BlasInfo info = find_and_pin();
    return info;
}

std::string describe(const BlasInfo& info) {
    const std::string kernels = info.core.empty() ? "" : ", " + info.core + " kernels";
    switch (info.threading) {
    case BlasThreading::NotOpenblas: return "the system's libblas.so.3";
    case BlasThreading::Sequential: return "OpenBLAS, serial build" + kernels;
    case BlasThreading::Pthreads: return "OpenBLAS, pthreads build" + kernels + " (its own threads set to one)";
    case BlasThreading::Openmp: return "OpenBLAS, OpenMP build" + kernels + " (its own threads set to one)";
    }
    return "";
}

}  // namespace bcid::linalg
