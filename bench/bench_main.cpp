// Google Benchmark entry point of bcid's benchmarks (see bench/RESULTS.md).
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
