// Registration on real organ meshes (the SOFA livers of ../shared/data): coarse, irregular
// surfaces with creases that are artefacts of the triangulation, unlike the paper's beam. Skipped
// when the shared data is not there.
#include <bcid/config.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/mesh/io/read_mesh.hpp>
#include <bcid/metrics/force_localisation.hpp>
#include <bcid/registration/registration.hpp>
#include <bcid/simulation/direct_simulation.hpp>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

namespace bcid::registration {
namespace {

namespace fs = std::filesystem;

fs::path sofa_dir() {
    const char* env = std::getenv("BCID_DATA_DIR");
    return fs::path(env && *env ? env : config::kSharedDataDir) / "sofa";
}

// A liver held on one side under gravity (cm meshes).
struct OrganCase {
    const char* file;
    double young_modulus;  // Pa
    Vec3 gravity;          // m/s^2
    Vec3 fixed_point;      // m: nodes on or behind the plane through it, normal `fixed_normal`
    Vec3 fixed_normal;
    friend void PrintTo(const OrganCase& c, std::ostream* os) { *os << c.file; }
};

constexpr double kMatchDistance = 0.002;  // m, as the evaluation
constexpr double kSignificant = 0.05;     // of the largest nodal force

class OrganRegistration : public ::testing::TestWithParam<OrganCase> {
protected:
    void SetUp() override {
        const fs::path path = sofa_dir() / GetParam().file;
        if (!fs::exists(path)) GTEST_SKIP() << "shared SOFA data not found: " << path;
        if (!BCID_WITH_GMSH) GTEST_SKIP() << "built without Gmsh";
        m_mesh = mesh::io::read_mesh(path, LengthUnit::Centimetre);
    }
    mesh::TetMesh m_mesh;
};

// Onto its own rest surface without gravity the liver stays where it is, with no force. Its
// surface has vertices whose face normals spread by more than the sharp angle without any sharp
// edge; those must not be taken for creases.
TEST_P(OrganRegistration, OntoItsOwnSurfaceNothingMoves) {
    RegistrationProblem p;
    p.source = m_mesh;
    p.target = mesh::extract_boundary(m_mesh.tets, m_mesh.num_nodes()).compact(m_mesh.rest_positions);
    p.material.young_modulus = GetParam().young_modulus;
    const RegistrationResult r = register_mesh(p, {});
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    EXPECT_LT(r.displacement.cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(r.solve.constraint_forces.cwiseAbs().maxCoeff(), 1e-12);
}

// Under gravity, held on one side: the registration converges onto the deformed surface, its
// forces carry the weight, they are found where the true supports are, and the registered state
// is at least as low in potential energy as the truth (which satisfies the same sliding
// constraints): the solver reached the constrained optimum, not a state stuck on wrong bindings.
TEST_P(OrganRegistration, UnderGravityReachesTheConstrainedOptimum) {
    simulation::SimulationScene scene;
    scene.mesh = m_mesh;
    scene.material.young_modulus = GetParam().young_modulus;
    scene.gravity = GetParam().gravity;
    scene.fixed = {simulation::HalfSpaceSelector{GetParam().fixed_point, GetParam().fixed_normal}};
    const simulation::SimulationResult truth = simulation::run_simulation(scene);
    ASSERT_TRUE(truth.solve.converged) << truth.solve.message;

    RegistrationProblem p;
    p.source = m_mesh;
    p.target = mesh::extract_boundary(m_mesh.tets, m_mesh.num_nodes()).compact(truth.solve.positions);
    p.target.positions = p.target.positions.cast<float>().cast<double>();  // as surface.stl
    p.material = scene.material;
    p.gravity = scene.gravity;
    const RegistrationResult r = register_mesh(p, {});
    ASSERT_TRUE(r.solve.converged) << r.solve.message;

    EXPECT_LT((r.resultant + GetParam().gravity.normalized() * truth.total_weight).norm(),
              1e-6 * truth.total_weight);
    EXPECT_LT(r.mean_distance, 1e-6);
    EXPECT_LE(r.potential_energy, truth.potential_energy)
        << "registered " << r.potential_energy << " J, truth " << truth.potential_energy << " J";
    const auto scores = metrics::localisation_scores(
        truth.solve.positions, metrics::significant_nodes(truth.constraint_force, kSignificant),
        metrics::significant_nodes(r.solve.constraint_forces, kSignificant), kMatchDistance);
    std::cout << GetParam().file << ": potential energy " << r.potential_energy << " J (truth "
              << truth.potential_energy << " J), control points " << r.mean_distance << " m mean, "
              << r.max_distance << " m max, precision " << scores.precision << ", recall "
              << scores.recall << "\n";
    EXPECT_GE(scores.recall, 0.8);
    EXPECT_GE(scores.precision, 0.5);
}

INSTANTIATE_TEST_SUITE_P(
    Sofa, OrganRegistration,
    ::testing::Values(OrganCase{"liver.msh", 3000.0, Vec3(0, -9.81, 0), Vec3(0, 0.046, 0), Vec3(0, -1, 0)},
                      OrganCase{"liver2.msh", 300.0, Vec3(0, 0, -9.81), Vec3(0, 0, 0.003), Vec3(0, 0, -1)}),
    [](const ::testing::TestParamInfo<OrganCase>& param) {
        const std::string file = param.param.file;
        return file.substr(0, file.find('.'));
    });

}  // namespace
}  // namespace bcid::registration
