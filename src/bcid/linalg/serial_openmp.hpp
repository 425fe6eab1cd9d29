// One-thread OpenMP regions run inline (target bcid::serial_openmp). Linking that target into an
// executable replaces libgomp's entry point for parallel regions, GOMP_parallel, for the
// executable's shared libraries: where a region can have one thread only (OMP_THREAD_LIMIT=1) it
// runs on the calling thread without libgomp's team set-up
// and its futex system call; every other region goes to libgomp unchanged. CHOLMOD's supernodal
// factorisation opens one such region per supernode (serial_openmp.cpp). The results are the
// same; the bcid tool, the tests and the benchmarks link it, a program of your own may.
#pragma once

namespace bcid::linalg {

/// Parallel regions this process has run inline and passed on to libgomp, since it started.
struct SerialOpenmpCounts {
    long inline_regions = 0;
    long forwarded_regions = 0;
};

/// The counts (only in executables that link bcid::serial_openmp).
SerialOpenmpCounts serial_openmp_counts();

}  // namespace bcid::linalg
