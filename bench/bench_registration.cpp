// Registration benchmarks: the paper's scenarios 1 and 2 (target = the direct run's surface),
// scenario 1 on the 35k- and ~100k-tet beams, the organ table's liver2; the rigid alignment of
// a target rotated by 120 degrees.
#include "bench_support.hpp"

#include <bcid/source_tree.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/mesh/io/read_mesh.hpp>
#include <bcid/mesh/io/read_surface.hpp>
#include <bcid/registration/registration.hpp>

#include <Eigen/Geometry>

#include <filesystem>
#include <numbers>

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
void BM_RegistrationBeam35k(benchmark::State& state) { run_registration(state, problem_for(scenario_one(kBeam35k))); }
void BM_RegistrationBeam100k(benchmark::State& state) { run_registration(state, problem_for(scenario_one(kBeam100k))); }

// The organ table's liver2 case (bench/organ_table.py): SOFA's liver2.msh (507 nodes, 1493 tets,
// cm), E 1 kPa, nu 0.45, held above z = 0.3 cm, gravity along -z.
void BM_RegistrationLiver2(benchmark::State& state) {
    const std::filesystem::path path = std::filesystem::path(config::kSharedDataDir) / "sofa" / "liver2.msh";
    if (!std::filesystem::exists(path)) {
        state.SkipWithError("shared SOFA data not found");
        return;
    }
    simulation::SimulationScene scene;
    scene.mesh = mesh::io::read_mesh(path, LengthUnit::Centimetre);
    scene.material = fem::Material{1000.0, 0.45, 1000.0};
    scene.gravity = Vec3(0.0, 0.0, -9.81);
    scene.fixed.push_back(simulation::HalfSpaceSelector{Vec3(0.0, 0.0, 0.003), Vec3(0.0, 0.0, -1.0)});
    run_registration(state, problem_for(scene));
}

// align_rigidly of `target`'s vertices, rotated by 120 degrees about (1, -2, 0.5) and shifted,
// onto `source`; counters: points, triangles, ICP passes of the final refinement.
void run_alignment(benchmark::State& state, const mesh::SurfaceMesh& target, const mesh::SurfaceMesh& source) {
    const Vec3 c = target.positions.colwise().mean().transpose();
    const Mat3 r = Eigen::AngleAxisd(2.0 * std::numbers::pi / 3.0, Vec3(1, -2, 0.5).normalized()).toRotationMatrix();
    const registration::RigidTransform motion{r, c - r * c + Vec3(0.01, -0.005, 0.004)};
    const MatX3 points = motion.apply(target.positions);
    Index iterations = 0;
    for (auto _ : state) iterations = registration::align_rigidly(points, source).iterations;
    state.counters["points"] = static_cast<double>(points.rows());
    state.counters["triangles"] = static_cast<double>(source.num_faces());
    state.counters["icp_passes"] = static_cast<double>(iterations);
}

// The smooth SOFA liver (2194 vertices, 4384 triangles, cm), from the shared data directory.
void BM_RigidAlignmentLiver(benchmark::State& state) {
    const std::filesystem::path path = std::filesystem::path(config::kSharedDataDir) / "sofa" / "liver-smooth.obj";
    if (!std::filesystem::exists(path)) {
        state.SkipWithError("shared SOFA data not found");
        return;
    }
    const mesh::SurfaceMesh liver = mesh::io::read_surface(path, LengthUnit::Centimetre);
    run_alignment(state, liver, liver);
}
// The paper's beam surface (632 vertices, 1260 triangles).
void BM_RigidAlignmentBeam(benchmark::State& state) {
    const mesh::TetMesh m = mesh::make_paper_beam();
    const mesh::SurfaceMesh beam = mesh::extract_boundary(m.tets, m.num_nodes()).compact(m.rest_positions);
    run_alignment(state, beam, beam);
}

BENCHMARK(BM_RigidAlignmentLiver)->Unit(benchmark::kMillisecond)->Iterations(10);
BENCHMARK(BM_RigidAlignmentBeam)->Unit(benchmark::kMillisecond)->Iterations(10);
BENCHMARK(BM_RegistrationScenarioOne)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_RegistrationScenarioTwo)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_RegistrationLiver2)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_RegistrationBeam35k)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_RegistrationBeam100k)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace bcid::bench
