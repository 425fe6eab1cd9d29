// St. Venant-Kirchhoff and neo-Hookean laws: analytic cases (uniaxial stress, simple shear,
// small strain), frame invariance, the stress as the energy's gradient and the tangent as the
// stress's, element by element and assembled.
#include <bcid/fem/hyperelastic.hpp>

#include <bcid/core/error.hpp>
#include <bcid/fem/corotational_model.hpp>
#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/simulation/direct_simulation.hpp>
#include <bcid/simulation/paper_scenarios.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/finite_difference.hpp"
#include "support/tiny_meshes.hpp"

namespace bcid::fem {
namespace hyperelastic_test {
namespace {

constexpr double kE = 5000.0, kNu = 0.45;
const Lame kLame = lame_parameters(Material{kE, kNu, 1000.0});
constexpr double kFdStep = 1e-7;
constexpr double kFdTol = 1e-6;
constexpr double kRound = 1e-12;
constexpr MaterialLaw kLaws[] = {MaterialLaw::StVenantKirchhoff, MaterialLaw::NeoHookean};

Mat3 deformed(std::mt19937& rng, double amount) {
    std::uniform_real_distribution<double> u(-amount, amount);
    Mat3 H = Mat3::Zero();
    for (int i = 0; i < 9; ++i) H.data()[i] = u(rng);
    return H;
}

TEST(Hyperelastic, RestHasNoEnergyNoStress) {
    for (const MaterialLaw law : kLaws) {
        const HyperelasticStress s = hyperelastic_stress(law, Mat3::Zero(), kLame);
        EXPECT_EQ(s.energy_density, 0.0) << to_string(law);
        EXPECT_LT(s.first_piola.norm(), kRound * kE) << to_string(law);
    }
}

// sigma of a uniaxial stress state: S11 = E E11 exactly for St. Venant-Kirchhoff (linear in
// the Green strain), with the lateral Green strain -nu E11.
TEST(Hyperelastic, StVenantKirchhoffUniaxialStressIsLinearInTheGreenStrain) {
    for (const double a : {0.7, 1.0 + 1e-6, 1.3, 1.6}) {
        const double E11 = 0.5 * (a * a - 1.0);
        const double b = std::sqrt(1.0 - 2.0 * kNu * E11);
        const Mat3 H = Vec3(a - 1.0, b - 1.0, b - 1.0).asDiagonal();
        const HyperelasticStress s = hyperelastic_stress(MaterialLaw::StVenantKirchhoff, H, kLame);
        EXPECT_NEAR(s.first_piola(0, 0), a * kE * E11, 1e-9 * kE) << a;  // P = F S
        EXPECT_NEAR(s.first_piola(1, 1), 0.0, 1e-9 * kE) << a;
        EXPECT_NEAR(s.first_piola(2, 2), 0.0, 1e-9 * kE) << a;
    }
}

// Simple shear F = I + g e1 e2^T (J = 1): the neo-Hookean Cauchy stress is mu (B - I),
// sigma_12 = mu g, sigma_11 = mu g^2, sigma_22 = sigma_33 = 0, whatever lambda.
TEST(Hyperelastic, NeoHookeanSimpleShearIsTheTextbooks) {
    for (const double g : {1e-4, 0.3, 1.0, 2.5}) {
        Mat3 H = Mat3::Zero();
        H(0, 1) = g;
        const HyperelasticStress s = hyperelastic_stress(MaterialLaw::NeoHookean, H, kLame);
        EXPECT_NEAR(s.J, 1.0, kRound);
        EXPECT_NEAR(s.cauchy(0, 1), kLame.mu * g, 1e-9 * kE) << g;
        EXPECT_NEAR(s.cauchy(1, 0), kLame.mu * g, 1e-9 * kE) << g;
        EXPECT_NEAR(s.cauchy(0, 0), kLame.mu * g * g, 1e-9 * kE) << g;
        EXPECT_NEAR(s.cauchy(1, 1), 0.0, 1e-9 * kE) << g;
        EXPECT_NEAR(s.cauchy(2, 2), 0.0, 1e-9 * kE) << g;
        // psi = mu/2 g^2 (tr B - 3 = g^2).
        EXPECT_NEAR(s.energy_density, 0.5 * kLame.mu * g * g, 1e-9 * kE * std::max(1.0, g * g)) << g;
    }
}

// Hydrostatic stretch F = s I: neo-Hookean pressure mu (s^2 - 1) / s^3 + lambda ln(s^3) / s^3.
TEST(Hyperelastic, NeoHookeanInflation) {
    for (const double st : {0.8, 1.1, 1.5}) {
        const HyperelasticStress s = hyperelastic_stress(MaterialLaw::NeoHookean, (st - 1.0) * Mat3::Identity(), kLame);
        const double J = st * st * st;
        const double p = (kLame.mu * (st * st - 1.0) + kLame.lambda * std::log(J)) / J;
        EXPECT_LT((s.cauchy - p * Mat3::Identity()).norm(), 1e-9 * kE) << st;
    }
}

// Small strain: both laws are linear elasticity to first order.
TEST(Hyperelastic, SmallStrainIsLinearElasticity) {
    std::mt19937 rng{3};
    for (const MaterialLaw law : kLaws) {
        const Mat3 H = deformed(rng, 1e-6);
        const Mat3 eps = 0.5 * (H + H.transpose());
        const Mat3 linear = kLame.lambda * eps.trace() * Mat3::Identity() + 2.0 * kLame.mu * eps;
        const HyperelasticStress s = hyperelastic_stress(law, H, kLame);
        EXPECT_LT((s.first_piola - linear).norm(), 1e-5 * linear.norm()) << to_string(law);
    }
}

TEST(Hyperelastic, FrameInvariance) {
    std::mt19937 rng{4};
    for (const MaterialLaw law : kLaws)
        for (int trial = 0; trial < 5; ++trial) {
            const Mat3 H = deformed(rng, 0.3);
            const Mat3 Q = test::random_rotation(rng);
            const HyperelasticStress a = hyperelastic_stress(law, H, kLame);
            const HyperelasticStress b = hyperelastic_stress(law, Q * (Mat3::Identity() + H) - Mat3::Identity(), kLame);
            EXPECT_NEAR(a.energy_density, b.energy_density, 1e-9 * std::abs(a.energy_density)) << to_string(law);
            EXPECT_LT((Q * a.first_piola - b.first_piola).norm(), 1e-9 * a.first_piola.norm()) << to_string(law);
            EXPECT_LT((Q * a.cauchy * Q.transpose() - b.cauchy).norm(), 1e-9 * a.cauchy.norm()) << to_string(law);
        }
}

TEST(Hyperelastic, StressIsTheGradientOfTheEnergyAndTheTangentItsDerivative) {
    std::mt19937 rng{5};
    for (const MaterialLaw law : kLaws)
        for (int trial = 0; trial < 10; ++trial) {
            const Mat3 H = deformed(rng, 0.3);
            const HyperelasticStress s = hyperelastic_stress(law, H, kLame);
            Mat3 gradient;
            Mat9 tangent;
            for (int m = 0; m < 9; ++m) {
                Mat3 Hp = H, Hm = H;
                Hp.data()[m] += kFdStep;
                Hm.data()[m] -= kFdStep;
                const HyperelasticStress p = hyperelastic_stress(law, Hp, kLame), q = hyperelastic_stress(law, Hm, kLame);
                gradient.data()[m] = (p.energy_density - q.energy_density) / (2 * kFdStep);
                const Mat3 dP = (p.first_piola - q.first_piola) / (2 * kFdStep);
                tangent.col(m) = Eigen::Map<const Vec9>(dP.data());
            }
            EXPECT_LT((gradient - s.first_piola).norm(), kFdTol * s.first_piola.norm()) << to_string(law);
            const Mat9 T = hyperelastic_tangent(law, s, kLame, Tangent::Consistent);
            EXPECT_LT((T - tangent).norm(), kFdTol * T.norm()) << to_string(law);
            EXPECT_LT((T - T.transpose()).norm(), kRound * T.norm()) << to_string(law);  // a Hessian
        }
}

TEST(Hyperelastic, ProjectedTangentIsPositiveSemiDefinite) {
    // St. Venant-Kirchhoff compressed to 40 %: its exact tangent is indefinite there.
    const Mat3 H = Vec3(-0.6, 0.0, 0.0).asDiagonal();
    const HyperelasticStress s = hyperelastic_stress(MaterialLaw::StVenantKirchhoff, H, kLame);
    const Mat9 exact = hyperelastic_tangent(MaterialLaw::StVenantKirchhoff, s, kLame, Tangent::Consistent);
    EXPECT_LT(Eigen::SelfAdjointEigenSolver<Mat9>(exact).eigenvalues().minCoeff(), 0.0);
    const Mat9 projected = hyperelastic_tangent(MaterialLaw::StVenantKirchhoff, s, kLame, Tangent::Projected);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat9>(projected).eigenvalues().minCoeff(), -kRound * projected.norm());
}

TEST(Hyperelastic, InvertedNeoHookeanElementHasNoEnergy) {
    const HyperelasticStress s = hyperelastic_stress(MaterialLaw::NeoHookean, Vec3(-1.5, 0.0, 0.0).asDiagonal(), kLame);
    EXPECT_LT(s.J, 0.0);
    EXPECT_TRUE(std::isinf(s.energy_density));
    EXPECT_FALSE(s.first_piola.allFinite());
}

TEST(Hyperelastic, LawNamesRoundTrip) {
    for (const MaterialLaw law : {MaterialLaw::Corotational, MaterialLaw::StVenantKirchhoff, MaterialLaw::NeoHookean})
        EXPECT_EQ(parse_material_law(to_string(law), "test"), law);
    EXPECT_THROW(parse_material_law("mooney_rivlin", "test"), Error);
}

// Assembled on a beam: the stiffness is the derivative of the internal forces, the forces the
// derivative of the energy; all three laws agree for small displacements.
TEST(Hyperelastic, ModelTangentAndForcesMatchFiniteDifferences) {
    const mesh::TetMesh mesh = mesh::make_beam({3, 3, 6}, Vec3(0.01, 0.01, 0.03));
    std::mt19937 rng{6};
    std::uniform_real_distribution<double> noise(-1e-3, 1e-3);
    MatX3 u = mesh.rest_positions * (test::random_rotation(rng).transpose() - Mat3::Identity());
    for (Index i = 0; i < u.size(); ++i) u.data()[i] += noise(rng);
    for (const MaterialLaw law : kLaws) {
        const CorotationalModel model(mesh, Material{kE, kNu, 1000.0, law});
        const ModelEvaluation e = model.evaluate(u, Tangent::Consistent);
        const auto f = [&](const VecX& y) { return model.internal_forces(as_rows(y)); };
        EXPECT_LT(test::relative_difference(MatX(-MatX(e.stiffness)), test::central_difference_jacobian(f, flat(u), 1e-8)),
                  kFdTol)
            << to_string(law);
        VecX gradient(u.size());
        for (Index v = 0; v < u.rows(); ++v)
            for (int d = 0; d < 3; ++d) {
                MatX3 up = u, um = u;
                up(v, d) += 1e-9;
                um(v, d) -= 1e-9;
                gradient[3 * v + d] = (model.evaluate(up, Tangent::Consistent, false).strain_energy -
                                       model.evaluate(um, Tangent::Consistent, false).strain_energy) / 2e-9;
            }
        // f_int = -dU/du (the internal forces oppose the deformation).
        EXPECT_LT((gradient + e.internal_forces).norm(), 1e-5 * e.internal_forces.norm()) << to_string(law);
    }
    const MatX3 small = 1e-7 * mesh.rest_positions;
    const VecX corotational = CorotationalModel(mesh, Material{kE, kNu, 1000.0}).internal_forces(small);
    for (const MaterialLaw law : kLaws)
        EXPECT_LT((CorotationalModel(mesh, Material{kE, kNu, 1000.0, law}).internal_forces(small) - corotational).norm(),
                  1e-5 * corotational.norm())
            << to_string(law);
}

// The paper's scenario 1 under each law: the sag (a ninth of the length, strains of 10-20 %
// at the clamped ends) within 10 % of the co-rotational one (measured: St. Venant-Kirchhoff
// 6.3 % less, neo-Hookean 5.1 % more), and the deformation large enough for the laws to differ.
TEST(Hyperelastic, PaperScenarioOneSagsAlikeUnderEachLaw) {
    simulation::SimulationScene scene = simulation::paper_scenario_one();
    const simulation::SimulationResult reference = simulation::run_simulation(scene);
    ASSERT_TRUE(reference.solve.converged);
    const double sag = reference.solve.displacements.col(1).minCoeff();
    for (const MaterialLaw law : kLaws) {
        scene.material.law = law;
        const simulation::SimulationResult r = simulation::run_simulation(scene);
        ASSERT_TRUE(r.solve.converged) << to_string(law) << ": " << r.solve.message;
        const double s = r.solve.displacements.col(1).minCoeff();
        EXPECT_NEAR(s / sag, 1.0, 0.10) << to_string(law);
        EXPECT_GT(std::abs(s / sag - 1.0), 1e-6) << to_string(law);
        EXPECT_LT((r.solve.constraint_forces.colwise().sum().transpose() - Vec3(0, r.total_weight, 0)).norm(),
                  1e-8 * r.total_weight)
            << to_string(law);
    }
}

}  // namespace
}  // namespace hyperelastic_test
}  // namespace bcid::fem
