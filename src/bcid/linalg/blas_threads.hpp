// Which BLAS the process uses and its own threads (OpenBLAS's). bcid's parallelism is its own
// (the parallel loops' threads, --threads); a BLAS that threads by itself would make the
// factorisation's rounding follow its thread count, so bcid keeps OpenBLAS on one thread.
#pragma once

#include <string>

namespace bcid::linalg {

/// OpenBLAS's build, as openblas_get_parallel() reports it.
enum class BlasThreading {
    NotOpenblas,  ///< another BLAS (or none found): nothing is changed
    Sequential,   ///< OpenBLAS built without threads (Debian's libopenblas0-serial)
    Pthreads,     ///< OpenBLAS built with its own thread pool (libopenblas0-pthread)
    Openmp,       ///< OpenBLAS built with OpenMP (libopenblas0-openmp)
};

struct BlasInfo {
    BlasThreading threading = BlasThreading::NotOpenblas;
    std::string config;  ///< openblas_get_config(), e.g. "OpenBLAS 0.3.21 NO_LAPACKE DYNAMIC_ARCH NO_AFFINITY Haswell MAX_THREADS=64"
    std::string core;    ///< openblas_get_corename(): the kernels it loaded, e.g. "Haswell"
};

/// The first call finds OpenBLAS (where the process's dgemm_ comes from, or libopenblas.so.0
/// when it is loaded) and, if it has threads of its own, sets them to one
/// (openblas_set_num_threads(1)); every call returns what it found. The factorisation calls it
/// before its first use of the BLAS. Thread-safe.
const BlasInfo& blas_info_with_one_blas_thread();

/// "OpenBLAS, pthreads build, Haswell kernels (its own threads set to one)" and the like, for
/// --version and summary.json (the kernels set the rounding: README, Determinism and threads).
std::string describe(const BlasInfo& info);

}  // namespace bcid::linalg
