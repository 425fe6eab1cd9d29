// Constraint benchmarks: scenario 2 end to end; the Delassus operator W = J K^-1 J^T for 1k, 5k
// and 10k rows on the ~100k-tet beam.
#include "bench_support.hpp"

#include <bcid/constraints/delassus.hpp>
#include <bcid/fem/corotational_model.hpp>

namespace bcid::bench {
namespace {

void BM_ScenarioTwoFullSolve(benchmark::State& state) { time_simulation(state, scenario_two()); }

// The same with Coulomb friction: mu 0.5 on the plane, 0.3 under the cube.
void BM_ScenarioTwoWithFriction(benchmark::State& state) {
    simulation::SimulationScene scene = scenario_two();
    scene.obstacle_friction = {0.5};
    scene.rigid_bodies[0].friction = 0.3;
    time_simulation(state, scene);
}

// Contact-like rows: one unit normal row per node on the beam's surface nodes, cycling through
// the three axes, on the 100k beam whose z = 0 face is held by rho J^T J.
void BM_DelassusOperator(benchmark::State& state) {
    const Index rows = state.range(0);
    const mesh::TetMesh m = mesh::make_beam(kBeam100k, Vec3(0.01, 0.01, 0.06));
    const fem::CorotationalModel model(m, fem::Material{5000.0, 0.45, 1000.0});
    SparseMatrix K = model.linear_stiffness();
    const double rho = 1000.0 * K.diagonal().mean();
    for (Index i = 0; i < m.num_nodes(); ++i)
        if (m.rest_positions(i, 2) < 1e-12)
            for (int a = 0; a < 3; ++a) K.coeffRef(3 * i + a, 3 * i + a) += rho;
    K.makeCompressed();
    linalg::SparseSolver solver;
    if (!solver.factorize(K).success) state.SkipWithError("factorisation failed");
    // Rows on the boundary nodes, one axis each, a second and third axis per node once every
    // boundary node has one (so 10k rows fit on the ~5k boundary nodes).
    std::vector<Index> boundary;
    for (Index i = 0; i < m.num_nodes(); ++i) {
        const Vec3 x = m.rest_positions.row(i);
        if (x.x() < 1e-9 || x.x() > 0.01 - 1e-9 || x.y() < 1e-9 || x.y() > 0.01 - 1e-9 ||
            x.z() < 1e-9 || x.z() > 0.06 - 1e-9)
            boundary.push_back(i);
    }
    std::vector<Triplet> t;
    Index row = 0;
    for (; row < rows && row < 3 * static_cast<Index>(boundary.size()); ++row) {
        const Index k = row % static_cast<Index>(boundary.size());
        const Index axis = (row / static_cast<Index>(boundary.size()) + k) % 3;
        t.emplace_back(static_cast<int>(row), static_cast<int>(3 * boundary[static_cast<size_t>(k)] + axis), 1.0);
    }
    SparseRowMatrix J(row, model.num_dofs());
    J.setFromTriplets(t.begin(), t.end());
    for (auto _ : state) {
        // Block size 0: the trailing-block method (no solves, its own factorisation).
        MatX W = state.range(1) > 0 ? constraints::delassus_operator(solver, J, state.range(1))
                                    : constraints::delassus_operator_node_rows(K, J);
        benchmark::DoNotOptimize(W.data());
    }
    state.counters["rows"] = static_cast<double>(row);
    state.counters["peak_rss_MiB"] = peak_rss_bytes() / (1024.0 * 1024.0);
}

BENCHMARK(BM_ScenarioTwoFullSolve)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ScenarioTwoWithFriction)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_DelassusOperator)->Args({1000, 128})->Args({1000, 512})->Args({5000, 512})->Args({1000, 0})->Args({5000, 0})->Args({10000, 0})->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace bcid::bench
