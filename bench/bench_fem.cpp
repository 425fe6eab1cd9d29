// Foundation benchmarks: assembly, one Newton step, the full scenario-1 solve (paper beam and
// a ~100k-tet beam), single thread.
#include "bench_support.hpp"

#include <bcid/constraints/fixed_constraints.hpp>

namespace bcid::bench {
namespace {

struct Prepared {
    simulation::SimulationScene scene;
    fem::CorotationalModel model;
    constraints::FixedNodes fixed;
    MatX3 displacement;  // a deformed state: the linear solution
    explicit Prepared(const std::array<int, 3>& nodes)
        : scene(scenario_one(nodes)), model(scene.mesh, scene.material) {
        const MatX3& X = model.rest_positions();
        for (Index i = 0; i < X.rows(); ++i)
            if (X(i, 2) < 1e-9 || X(i, 2) > 0.06 - 1e-9) fixed.nodes.push_back(i);
        fixed.targets.resize(static_cast<Index>(fixed.nodes.size()), 3);
        for (size_t k = 0; k < fixed.nodes.size(); ++k) fixed.targets.row(static_cast<Index>(k)) = X.row(fixed.nodes[k]);
        displacement = MatX3::Zero(X.rows(), 3);
        displacement.col(1) = -0.5 * X.col(2).cwiseProduct((0.06 - X.col(2).array()).matrix());
    }
};

std::array<int, 3> nodes_of(const benchmark::State& state) {
    return state.range(0) == 0 ? std::array<int, 3>{6, 6, 30} : kBeam100k;
}

void BM_Assembly(benchmark::State& state) {
    const Prepared p(nodes_of(state));
    fem::ModelEvaluation e;
    for (auto _ : state) {
        p.model.evaluate_into(p.displacement, fem::Tangent::Consistent, true, e);
        benchmark::DoNotOptimize(e.stiffness.valuePtr());
    }
    state.counters["tets"] = static_cast<double>(p.scene.mesh.num_tets());
}

void BM_NewtonStep(benchmark::State& state) {
    const Prepared p(nodes_of(state));
    const VecX f = p.model.gravity_forces(p.scene.gravity);
    linalg::SparseSolver solver;
    fem::ModelEvaluation e;
    for (auto _ : state) {
        p.model.evaluate_into(p.displacement, fem::Tangent::Consistent, true, e);
        const auto set = constraints::fixed_node_constraints(p.fixed, p.model.rest_positions() + p.displacement);
        auto step = constraints::constrained_step(e.stiffness, e.internal_forces + f, set, solver);
        benchmark::DoNotOptimize(step.dx.data());
    }
}

void BM_ScenarioOneFullSolve(benchmark::State& state) { time_simulation(state, scenario_one(nodes_of(state))); }

BENCHMARK(BM_Assembly)->Arg(0)->Arg(1)->ArgName("beam100k")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NewtonStep)->Arg(0)->Arg(1)->ArgName("beam100k")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ScenarioOneFullSolve)->Arg(0)->ArgName("beam100k")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ScenarioOneFullSolve)->Arg(1)->ArgName("beam100k")->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace bcid::bench
