// Registration benchmarks: the paper's scenarios 1 and 2 (target = the direct run's surface)
// and scenario 1 on the ~100k-tet beam.
#include "bench_support.hpp"

#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/registration/registration.hpp>

namespace bcid::bench {
namespace {

registration::RegistrationProblem problem_for(const simulation::SimulationScene& scene) {
    const simulation::SimulationResult truth = simulation::run_simulation(scene);
    registration::RegistrationProblem p;
    p.source = scene.mesh;
    p.target = mesh::extract_boundary(scene.mesh.tets, scene.mesh.num_nodes()).compact(truth.solve.positions);
    p.target.positions = p.target.positions.cast<float>().cast<double>();  // as surface.stl
    p.material = scene.material;
    p.gravity = scene.gravity;
    return p;
}

void run_registration(benchmark::State& state, const registration::RegistrationProblem& p) {
    Index iterations = 0;
    for (auto _ : state) {
        const auto r = registration::register_mesh(p, {});
        if (!r.solve.converged) state.SkipWithError("did not converge");
        iterations = r.approach_iterations + r.solve.iterations;
    }
    state.counters["newton_iterations"] = static_cast<double>(iterations);
    state.counters["control_points"] = static_cast<double>(p.target.num_vertices());
    state.counters["peak_rss_MiB"] = peak_rss_bytes() / (1024.0 * 1024.0);
}

void BM_RegistrationScenarioOne(benchmark::State& state) { run_registration(state, problem_for(scenario_one())); }
void BM_RegistrationScenarioTwo(benchmark::State& state) { run_registration(state, problem_for(scenario_two())); }
void BM_RegistrationBeam100k(benchmark::State& state) { run_registration(state, problem_for(scenario_one(kBeam100k))); }

BENCHMARK(BM_RegistrationScenarioOne)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_RegistrationScenarioTwo)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_RegistrationBeam100k)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace bcid::bench
