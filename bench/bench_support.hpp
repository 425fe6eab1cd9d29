// Shared scenes and counters for the benchmarks.
#pragma once

#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/simulation/direct_simulation.hpp>
#include <bcid/simulation/paper_scenarios.hpp>

#include <benchmark/benchmark.h>

#include <sys/resource.h>

namespace bcid::bench {

/// Peak resident set size of this process so far (bytes).
inline double peak_rss_bytes() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<double>(usage.ru_maxrss) * 1024.0;
}

/// The paper's scenario 1 on a beam of nodes[0] x nodes[1] x nodes[2] nodes (default 6 x 6 x 30).
inline simulation::SimulationScene scenario_one(const std::array<int, 3>& nodes = {6, 6, 30}) {
    return simulation::paper_scenario_one(nodes);
}

/// The paper's scenario 2.
inline simulation::SimulationScene scenario_two() { return simulation::paper_scenario_two(); }

/// Times run_simulation(scene) end to end; counters: Newton iterations and peak memory.
inline void time_simulation(benchmark::State& state, const simulation::SimulationScene& scene) {
    Index iterations = 0;
    for (auto _ : state) {
        const auto r = simulation::run_simulation(scene);
        if (!r.solve.converged) state.SkipWithError("did not converge");
        iterations = r.solve.iterations;
    }
    state.counters["newton_iterations"] = static_cast<double>(iterations);
    state.counters["peak_rss_MiB"] = peak_rss_bytes() / (1024.0 * 1024.0);
}

/// The refined beam of about 100k tets: 16 x 16 x 76 nodes (101250 tets), same size as the paper's.
inline constexpr std::array<int, 3> kBeam100k{16, 16, 76};

/// The paper's beam refined to 11 x 11 x 60 nodes (35400 tets), the issue-15 mid-size case.
inline constexpr std::array<int, 3> kBeam35k{11, 11, 60};

}  // namespace bcid::bench
