// Registration on real organ meshes (the SOFA livers of ../shared/data): coarse, irregular
// surfaces with creases that are artefacts of the triangulation, unlike the paper's beam. Skipped
// when the shared data is not there.
#include <bcid/config.hpp>
#include <bcid/source_tree.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/mesh/io/read_mesh.hpp>
#include <bcid/metrics/force_localisation.hpp>
#include <bcid/registration/attempt_plan.hpp>
#include <bcid/registration/registration.hpp>
#include <bcid/simulation/direct_simulation.hpp>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bcid::registration {
namespace registration_organs_test {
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

// Registration of the scene's mesh onto the surface of its truth, as surface.stl stores it.
RegistrationProblem problem_onto(const simulation::SimulationScene& scene, const simulation::SimulationResult& truth) {
    RegistrationProblem p;
    p.source = scene.mesh;
    p.target = mesh::extract_boundary(scene.mesh.tets, scene.mesh.num_nodes()).compact(truth.solve.positions);
    p.target.positions = p.target.positions.cast<float>().cast<double>();
    p.material = scene.material;
    p.gravity = scene.gravity;
    return p;
}

// The organ of `c` held on one side under gravity.
simulation::SimulationScene held_scene(const mesh::TetMesh& mesh, const OrganCase& c) {
    simulation::SimulationScene scene;
    scene.mesh = mesh;
    scene.material.young_modulus = c.young_modulus;
    scene.gravity = c.gravity;
    scene.fixed = {simulation::HalfSpaceSelector{c.fixed_point, c.fixed_normal}};
    return scene;
}

// The SOFA mesh `file` in cm, or none when the shared data or Gmsh is missing (the test skips).
std::optional<mesh::TetMesh> sofa_mesh(const char* file) {
    const fs::path path = sofa_dir() / file;
    if (!fs::exists(path) || !BCID_WITH_GMSH) return std::nullopt;
    return mesh::io::read_mesh(path, LengthUnit::Centimetre);
}

class OrganRegistration : public ::testing::TestWithParam<OrganCase> {
protected:
    void SetUp() override {
        const fs::path path = sofa_dir() / GetParam().file;
        if (!fs::exists(path)) GTEST_SKIP() << "shared SOFA data not found: " << path;
        if (!BCID_WITH_GMSH) GTEST_SKIP() << "built without Gmsh";
        m_mesh = mesh::io::read_mesh(path, LengthUnit::Centimetre);
    }
    // The organ held on one side under gravity.
    [[nodiscard]] simulation::SimulationScene held_scene() const { return registration_organs_test::held_scene(m_mesh, GetParam()); }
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
    const simulation::SimulationScene scene = held_scene();
    const simulation::SimulationResult truth = simulation::run_simulation(scene);
    ASSERT_TRUE(truth.solve.converged) << truth.solve.message;

    const RegistrationResult r = register_mesh(problem_onto(scene, truth), {});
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

// The floor for rigid pre-alignment: a target rotated by 120 or 180 degrees (and
// shifted) registers, with `align`, to the figures of the unrotated target with `align`, within
// 1.1 times (the alignment undoes the rotation: the two aligned targets are the same up to the
// ICP's tolerance). The liver has no symmetry, so its pose is unique; a straight beam has eight
// poses that no rigid fit tells apart (see test_rigid_alignment.cpp).
TEST_P(OrganRegistration, RotatedTargetWithAlignRegistersAsTheUnrotated) {
    constexpr double kFloor = 1.1;
    const simulation::SimulationScene scene = held_scene();
    const simulation::SimulationResult truth = simulation::run_simulation(scene);
    ASSERT_TRUE(truth.solve.converged) << truth.solve.message;
    const RegistrationProblem p = problem_onto(scene, truth);
    RegistrationOptions options;
    options.align = true;
    const auto figures = [&](const RegistrationProblem& q) {
        const RegistrationResult r = register_mesh(q, options);
        EXPECT_TRUE(r.solve.converged) << r.solve.message;
        EXPECT_TRUE(r.alignment && r.alignment->converged && !r.alignment->far);
        const auto scores = metrics::localisation_scores(
            truth.solve.positions, metrics::significant_nodes(truth.constraint_force, kSignificant),
            metrics::significant_nodes(r.solve.constraint_forces, kSignificant), kMatchDistance);
        return std::array<double, 4>{r.potential_energy, r.max_distance, scores.precision, scores.recall};
    };
    const std::array<double, 4> unrotated = figures(p);
    const Vec3 c = p.target.positions.colwise().mean().transpose();
    for (const auto& [angle, axis] : {std::pair{120.0, Vec3(1, -2, 0.5)}, std::pair{180.0, Vec3(0, 1, 0)},
                                      std::pair{180.0, Vec3(1, 1, 0)}}) {
        const Mat3 turn = Eigen::AngleAxisd(angle * std::numbers::pi / 180.0, axis.normalized()).toRotationMatrix();
        RegistrationProblem q = p;
        q.target.positions = (p.target.positions * turn.transpose()).rowwise() +
                             (c - turn * c + Vec3(0.01, -0.004, 0.006)).transpose();
        const std::array<double, 4> rotated = figures(q);
        const std::string where = std::to_string(angle) + " deg";
        EXPECT_NEAR(rotated[0], unrotated[0], (kFloor - 1.0) * std::abs(unrotated[0])) << where;  // potential energy
        EXPECT_LE(rotated[1], kFloor * unrotated[1] + 1e-9) << where;  // max control-point distance (m)
        EXPECT_GE(rotated[2], unrotated[2] / kFloor) << where;         // localisation precision
        EXPECT_GE(rotated[3], unrotated[3] / kFloor) << where;         // and recall
    }
}

// An alignment that ends at its cap (one pass here) or far is logged as a warning naming the RMS
// distance and the threshold; the registration goes on.
TEST_P(OrganRegistration, AlignmentAtItsCapWarnsAndProceeds) {
    RegistrationProblem p;
    p.source = m_mesh;
    p.target = mesh::extract_boundary(m_mesh.tets, m_mesh.num_nodes()).compact(m_mesh.rest_positions);
    const Mat3 turn = Eigen::AngleAxisd(2.0, Vec3(1, 1, 0).normalized()).toRotationMatrix();
    p.target.positions = p.target.positions * turn.transpose();
    p.material.young_modulus = GetParam().young_modulus;
    RegistrationOptions options;
    options.align = true;
    options.alignment.max_iterations = 1;
    std::vector<std::string> warnings;
    const Logger logger([&](LogLevel level, std::string_view message) {
        if (level == LogLevel::Warning) warnings.emplace_back(message);
    });
    const RegistrationResult r = register_mesh(p, options, logger);
    ASSERT_TRUE(r.alignment);
    EXPECT_FALSE(r.alignment->converged);
    ASSERT_FALSE(warnings.empty());
    EXPECT_NE(warnings.front().find("rigid alignment at its cap: RMS distance"), std::string::npos) << warnings.front();
    EXPECT_NE(warnings.front().find("(warning above 3.00 %)"), std::string::npos) << warnings.front();
    EXPECT_TRUE(r.solve.converged) << r.solve.message;  // the search alone came close enough
}

// Issue 11's case b: liver2 at E = 100 Pa sags by 7.6 mm on 13 mm under its weight, held on its
// lower side. The direct approaches from rest and from the rigid start do not settle (the soft
// body slides along rows that hold only its normal motion); the exact rows from the first
// stiffness continuation converge, their Newton steps damped to 2 % of the body's size (full steps
// overshoot to metres), and the forces lie at the support.
TEST(SoftLiverRegistration, AtAHundredPascalsTheDampedExactRowsConverge) {
    const std::optional<mesh::TetMesh> liver2 = sofa_mesh("liver2.msh");
    if (!liver2) GTEST_SKIP() << "shared SOFA data or Gmsh not found";
    const simulation::SimulationScene scene =
        held_scene(*liver2, {"liver2.msh", 100.0, Vec3(0, 0, -9.81), Vec3(0, 0, 0.003), Vec3(0, 0, -1)});
    const simulation::SimulationResult truth = simulation::run_simulation(scene);
    ASSERT_TRUE(truth.solve.converged) << truth.solve.message;

    const RegistrationOptions options;
    const RegistrationResult r = register_mesh(problem_onto(scene, truth), options);
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    EXPECT_LE(r.attempts, 3);
    EXPECT_TRUE(r.exact_damped);  // its full steps did not converge
    EXPECT_FALSE(r.exact_load_ramped);
    const auto scores = metrics::localisation_scores(
        truth.solve.positions, metrics::significant_nodes(truth.constraint_force, kSignificant),
        metrics::significant_nodes(r.solve.constraint_forces, kSignificant), kMatchDistance);
    // Measured: recall 1.00, precision 0.77 (0.97 / 0.47 with full steps, converged only by its
    // last attempt's load ramp).
    EXPECT_GE(scores.recall, 0.95);
    EXPECT_GE(scores.precision, 0.7);
    // Elements turned inside out by the registered shape are counted, and warned of when there
    // are any (measured: 4 of 1493, in process and through the CLI).
    const fem::CorotationalModel model(*liver2, scene.material);
    const Index inverted = model.count_inverted_elements(r.solve.displacements);
    EXPECT_EQ(r.inverted_elements, inverted);
    const bool warned = std::any_of(r.warnings.begin(), r.warnings.end(), [&](const std::string& w) {
        return w.find(fmt::format("converged with {} of 1493 elements inverted", inverted)) != std::string::npos;
    });
    EXPECT_EQ(warned, inverted > 0);
    std::cout << "liver2 at 100 Pa: " << inverted << " elements inverted in the registered mesh\n";
}

// The coarse liver at E = 300 Pa sags by 39 mm, 80 % of its height, under its weight: no attempt
// converges (the approach finds no binding for a shape this far from the rest shape). What is
// reported is the attempt whose exact rows came closest, the smallest residual against its load
// scale among every attempt's exact rows, not the last attempt (whose approach did not settle).
TEST(SoftLiverRegistration, WhenNoAttemptConvergesTheClosestIsReported) {
    const std::optional<mesh::TetMesh> liver = sofa_mesh("liver.msh");
    if (!liver) GTEST_SKIP() << "shared SOFA data or Gmsh not found";
    const simulation::SimulationScene scene =
        held_scene(*liver, {"liver.msh", 300.0, Vec3(0, -9.81, 0), Vec3(0, 0.046, 0), Vec3(0, -1, 0)});
    const simulation::SimulationResult truth = simulation::run_simulation(scene);
    ASSERT_TRUE(truth.solve.converged) << truth.solve.message;

    // Each failed attempt is logged with what ended it before the next begins; the exact rows'
    // failures are Newton's (the approach's read "the direct approach did not settle").
    std::vector<std::string> failures;
    const Logger logger([&](LogLevel, std::string_view message) {
        constexpr std::string_view kFailed = "registration did not converge (";
        if (message.starts_with(kFailed) && message.substr(kFailed.size()).starts_with("Newton"))
            failures.emplace_back(message.substr(kFailed.size()));
    });
    const RegistrationResult r = register_mesh(problem_onto(scene, truth), RegistrationOptions{}, logger);
    ASSERT_FALSE(r.solve.converged);
    ASSERT_GE(failures.size(), 2u) << "the case no longer fails in several attempts' exact rows";
    EXPECT_GT(r.attempts, static_cast<Index>(failures.size()));
    // The ratio as the messages print it: "... N = 3.57e-02 of the load".
    const auto ratio = [](const std::string& message) {
        const size_t at = message.find(" N = ");
        EXPECT_NE(at, std::string::npos) << message;
        return std::stod(message.substr(at + 5));
    };
    ASSERT_GT(r.solve.load, 0.0);
    const double reported = r.solve.residual / r.solve.load;
    EXPECT_TRUE(r.solve.message.starts_with("Newton")) << r.solve.message;
    for (const std::string& f : failures) EXPECT_LE(reported, ratio(f) * (1.0 + 1e-2)) << f;
    EXPECT_NEAR(reported, ratio(r.solve.message), 1e-2 * reported) << r.solve.message;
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
}  // namespace registration_organs_test
}  // namespace bcid::registration
