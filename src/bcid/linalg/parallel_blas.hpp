// BLAS-3 calls split into a fixed partition and run on the parallel loops' threads (target
// bcid::parallel_blas). Linking that target into an executable replaces the BLAS library's
// dgemm_, dsyrk_ and dtrsm_ for the executable's shared libraries (CHOLMOD's supernodal
// factorisation): a large call is cut into parts whose boundaries follow its sizes only, each
// part one call of the library's own function on a block of the output, run on the threads of
// bcid's parallel loops (--threads, BCID_THREADS). The outputs are the same to the bit for any
// thread count; on OpenBLAS's AVX2 and older kernels they are the whole call's, bit for bit
// (parallel_blas.cpp; not on its AVX-512 kernels). Only a
// BLAS that can be called from several threads at once is split (OpenBLAS's pthreads build;
// Debian's libopenblas0-pthread): with another every call goes through whole. The bcid tool, the
// tests and the benchmarks link it; a program of your own may.
#pragma once

namespace bcid::linalg {

/// Part boundaries are multiples of this (rows or columns of the output).
inline constexpr int kBlasPartAlign = 16;
/// A call is cut into parts of at least this many floating-point operations...
inline constexpr double kBlasPartFlops = 1e7;
/// ...and into at most this many.
inline constexpr int kBlasMaxParts = 4;
/// dsyrk is split only up to this inner dimension (OpenBLAS's dsyrk and dgemm block it alike there).
inline constexpr int kBlasSyrkMaxInner = 256;

/// Calls this process has split into parts and passed on whole, since it started (a call of one
/// part, or any call on a BLAS that is not split, counts as whole).
struct ParallelBlasCounts {
    long split_calls = 0;
    long whole_calls = 0;
};

/// The counts (only in executables that link bcid::parallel_blas).
ParallelBlasCounts parallel_blas_counts();

/// True when this process splits the calls (its BLAS is OpenBLAS's pthreads build).
bool parallel_blas_splits();

}  // namespace bcid::linalg
