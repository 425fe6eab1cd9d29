// Google Benchmark entry point of bcid's benchmarks (see bench/RESULTS.md). BCID_THREADS=N caps
// the TBB loops at N threads, as `bcid --threads N` does (default: every core).
#include <benchmark/benchmark.h>

#include <tbb/global_control.h>

#include <cstdlib>
#include <memory>

int main(int argc, char** argv) {
    std::unique_ptr<tbb::global_control> threads;
    if (const char* n = std::getenv("BCID_THREADS"); n && std::atoi(n) > 0)
        threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                        static_cast<size_t>(std::atoi(n)));
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::AddCustomContext("bcid_threads", threads ? std::getenv("BCID_THREADS") : "all cores");
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
