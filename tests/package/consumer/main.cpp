// The paper's scenario 1 through an installed bcid: the direct simulation makes the truth, the
// registration identifies its boundary conditions; exits 0 when the identified forces carry the
// beam's weight and the truth goes through a .vtu and back (VTK's writer and reader, which a
// static library's consumer links by name: bcid.pc's Libs.private).
#include <bcid/config.hpp>
#include <bcid/core/build_info.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/mesh/io/read_mesh.hpp>
#include <bcid/mesh/io/write_mesh.hpp>
#include <bcid/registration/registration.hpp>
#include <bcid/simulation/direct_simulation.hpp>
#include <bcid/simulation/paper_scenarios.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>

int main() {
    using namespace bcid;
    const simulation::SimulationScene scene = simulation::paper_scenario_one();
    const simulation::SimulationResult truth = simulation::run_simulation(scene);
    if (!truth.solve.converged) {
        std::fprintf(stderr, "simulation did not converge: %s\n", truth.solve.message.c_str());
        return 1;
    }
    const std::filesystem::path vtu = std::filesystem::temp_directory_path() / "bcid-consumer-truth.vtu";
    mesh::io::write_mesh(vtu, truth.solve.positions, scene.mesh.tets);
    const mesh::TetMesh back = mesh::io::read_mesh(vtu);
    std::filesystem::remove(vtu);
    if (back.num_nodes() != scene.mesh.num_nodes() || back.rest_positions != truth.solve.positions) {
        std::fprintf(stderr, "the truth did not come back from %s\n", vtu.c_str());
        return 1;
    }
    registration::RegistrationProblem p;
    p.source = scene.mesh;
    p.target = mesh::extract_boundary(scene.mesh.tets, scene.mesh.num_nodes()).compact(truth.solve.positions);
    p.target_name = "truth";
    p.material = scene.material;
    p.gravity = scene.gravity;
    const registration::RegistrationResult r = registration::register_mesh(p, {});
    const double error = std::abs(r.resultant.y() - truth.total_weight) / truth.total_weight;
    std::printf("bcid %s (%s): scenario 1 registered in %d iterations, weight %.6g N, identified %.6g N\n",
                config::kVersion, build_info().licence.c_str(), static_cast<int>(r.solve.iterations),
                truth.total_weight, r.resultant.y());
    return r.solve.converged && error < 1e-6 ? 0 : 1;
}
