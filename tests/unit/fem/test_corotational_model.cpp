#include <bcid/fem/corotational_model.hpp>

#include <bcid/core/error.hpp>
#include <bcid/fem/element_stiffness.hpp>
#include <bcid/mesh/beam_mesh.hpp>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <tbb/global_control.h>

#include <numbers>
#include <random>

#include "support/finite_difference.hpp"
#include "support/tiny_meshes.hpp"

namespace bcid::fem {
namespace corotational_model_test {
namespace {

constexpr double kZeroTol = 1e-10;
constexpr double kFdTol = 1e-6;
const Material kMaterial{5000.0, 0.45, 1000.0};

class CorotationalModelBeam : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        s_mesh = new mesh::TetMesh(mesh::make_beam({3, 3, 6}, Vec3(0.01, 0.01, 0.03)));
        s_model = new CorotationalModel(*s_mesh, kMaterial);
    }
    static void TearDownTestSuite() {
        delete s_model;
        delete s_mesh;
    }
    // Force scale: E times a face area of the beam.
    static double force_scale() { return kMaterial.young_modulus * 1e-4; }
    static mesh::TetMesh* s_mesh;
    static CorotationalModel* s_model;
};
mesh::TetMesh* CorotationalModelBeam::s_mesh = nullptr;
CorotationalModel* CorotationalModelBeam::s_model = nullptr;

TEST_F(CorotationalModelBeam, QuarterTurnGivesZeroForceAndStress) {
    const Mat3 R = Eigen::AngleAxisd(std::numbers::pi / 2, Vec3(1, 1, 0).normalized()).toRotationMatrix();
    const MatX3 x = (s_mesh->rest_positions * R.transpose()).rowwise() + Eigen::RowVector3d(0.1, 0.2, -0.3);
    const MatX3 u = x - s_mesh->rest_positions;
    const ModelEvaluation e = s_model->evaluate(u, Tangent::Consistent, false);
    EXPECT_LT(e.internal_forces.cwiseAbs().maxCoeff(), kZeroTol * force_scale());
    EXPECT_LT(s_model->von_mises_stress(u).nodal.maxCoeff(), kZeroTol * kMaterial.young_modulus);
    // A stretch of 1 % is not zero, so the check above can fail.
    const MatX3 stretch = s_mesh->rest_positions * 0.01;
    EXPECT_GT(s_model->internal_forces(stretch).cwiseAbs().maxCoeff(), 1e-4 * force_scale());
}

TEST_F(CorotationalModelBeam, TangentMatchesCentralDifferencesOfInternalForces) {
    std::mt19937 rng{0};
    std::uniform_real_distribution<double> noise(-5e-4, 5e-4);
    const Mat3 R = test::random_rotation(rng);
    MatX3 x = s_mesh->rest_positions * R.transpose();
    for (Index i = 0; i < x.size(); ++i) x.data()[i] += noise(rng);
    const MatX3 u = x - s_mesh->rest_positions;
    const SparseMatrix K = s_model->evaluate(u, Tangent::Consistent).stiffness;
    const auto f = [&](const VecX& y) { return s_model->internal_forces(as_rows(y)); };
    const MatX fd = test::central_difference_jacobian(f, flat(u), 1e-8);
    EXPECT_LT(test::relative_difference(MatX(-MatX(K)), fd), kFdTol);
    // The R K R^T approximation does not match: the test above can tell them apart.
    const SparseMatrix K_rkr = s_model->evaluate(u, Tangent::RotatedLinear).stiffness;
    EXPECT_GT(test::relative_difference(MatX(-MatX(K_rkr)), fd), 1e-4);
}

TEST_F(CorotationalModelBeam, StiffnessIsSymmetric) {
    MatX3 u = MatX3::Zero(s_mesh->num_nodes(), 3);
    u.col(1) = 10.0 * s_mesh->rest_positions.col(2).cwiseProduct(s_mesh->rest_positions.col(2));  // bend
    const SparseMatrix K = s_model->evaluate(u, Tangent::Consistent).stiffness;
    EXPECT_LT(MatX(K - SparseMatrix(K.transpose())).cwiseAbs().maxCoeff(), 1e-9 * MatX(K).cwiseAbs().maxCoeff());
}

TEST_F(CorotationalModelBeam, LumpedMassesSumToTheMass) {
    EXPECT_NEAR(s_model->lumped_masses().sum(), kMaterial.density * 0.01 * 0.01 * 0.03, 1e-15);
    const VecX g = s_model->gravity_forces(Vec3(0, -9.81, 0));
    EXPECT_NEAR(g.sum(), -9.81 * kMaterial.density * 3e-6, 1e-15);
}

TEST(CorotationalModel, RejectsInvertedTetAndBadMaterial) {
    mesh::TetMesh m = test::single_tet(0.01);
    std::swap(m.tets(0, 1), m.tets(0, 2));
    EXPECT_THROW(CorotationalModel(m, kMaterial, "inverted.vtu"), Error);
    const mesh::TetMesh ok = test::single_tet(0.01);
    EXPECT_THROW(CorotationalModel(ok, Material{5000.0, 0.5, 1000.0}), Error);
    EXPECT_THROW(CorotationalModel(ok, Material{0.0, 0.3, 1000.0}), Error);
    EXPECT_NO_THROW(CorotationalModel(ok, kMaterial));
}


// The paper beam (4350 tets, 34 blocks of 128 in several colours) deformed by a random field:
// the parallel element loop gives the same bits on one and on two threads, and the same values
// as a plain sum over the tets in order (to rounding).
TEST(CorotationalModel, ParallelAssemblyIsBitIdenticalForOneAndTwoThreads) {
    const mesh::TetMesh m = mesh::make_paper_beam();
    const CorotationalModel model(m, kMaterial);
    std::mt19937 rng{5};
    std::uniform_real_distribution<double> u(-1e-3, 1e-3);
    MatX3 d(m.num_nodes(), 3);
    for (Index i = 0; i < d.size(); ++i) d.data()[i] = u(rng);
    const auto run = [&](size_t threads) {
        const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        return model.evaluate(d, Tangent::Consistent, true);
    };
    const ModelEvaluation one = run(1), two = run(2);
    EXPECT_TRUE(one.internal_forces == two.internal_forces);
    ASSERT_EQ(one.stiffness.nonZeros(), two.stiffness.nonZeros());
    EXPECT_TRUE(std::equal(one.stiffness.valuePtr(), one.stiffness.valuePtr() + one.stiffness.nonZeros(),
                           two.stiffness.valuePtr()));
    EXPECT_EQ(one.strain_energy, two.strain_energy);

    // Reference: the tets one by one in order.
    VecX f = VecX::Zero(model.num_dofs());
    double energy = 0.0;
    const Lame lame = lame_parameters(kMaterial);
    for (Index t = 0; t < m.num_tets(); ++t) {
        const CorotatedStress s = corotated_stress_from_gradient(model.displacement_gradient(d, t), lame);
        const TetShape shape = tet_shape(m.rest_positions.row(m.tets(t, 0)).transpose(),
                                         m.rest_positions.row(m.tets(t, 1)).transpose(),
                                         m.rest_positions.row(m.tets(t, 2)).transpose(),
                                         m.rest_positions.row(m.tets(t, 3)).transpose());
        energy += shape.rest_volume * s.energy_density;
        const Vec12 fe = element_force(shape, s.first_piola);
        for (int a = 0; a < 4; ++a) f.segment<3>(3 * m.tets(t, a)) += fe.segment<3>(3 * a);
    }
    EXPECT_LT((one.internal_forces - f).norm(), 1e-12 * f.norm());
    EXPECT_NEAR(one.strain_energy, energy, 1e-12 * energy);
    EXPECT_EQ(one.element_energy.size(), m.num_tets());
}

// The stiffness assembled from the kept states (the second pass) is the stiffness of the tets'
// own states: against a reference made tet by tet in order, from each tet's gradient, for every
// tangent, on a state turned by 40 degrees and strained; the stresses from the kept states are
// von_mises_stress's (its own polar decompositions) to the bit.
TEST(CorotationalModel, StiffnessAndStressFromKeptStatesAreTheTetsOwn) {
    const mesh::TetMesh m = mesh::make_paper_beam();
    const CorotationalModel model(m, kMaterial);
    std::mt19937 rng{7};
    std::uniform_real_distribution<double> u(-2e-3, 2e-3);
    const Mat3 turn = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    MatX3 d(m.num_nodes(), 3);
    for (Index i = 0; i < m.num_nodes(); ++i) {
        const Vec3 x = m.rest_positions.row(i).transpose();
        d.row(i) = (turn * x - x + Vec3(u(rng), u(rng), u(rng))).transpose();
    }
    const Lame lame = lame_parameters(kMaterial);
    const linalg::AssemblyPattern pattern(m.tets, m.num_nodes());
    ModelEvaluation kept;
    model.evaluate_forces_into(d, kept);
    ASSERT_EQ(static_cast<Index>(kept.element_states.size()), m.num_tets());
    for (const Tangent tangent : {Tangent::Consistent, Tangent::RotatedLinear, Tangent::Projected}) {
        SparseMatrix reference = pattern.zero_matrix();
        for (Index t = 0; t < m.num_tets(); ++t) {
            const TetShape shape = tet_shape(m.rest_positions.row(m.tets(t, 0)).transpose(),
                                             m.rest_positions.row(m.tets(t, 1)).transpose(),
                                             m.rest_positions.row(m.tets(t, 2)).transpose(),
                                             m.rest_positions.row(m.tets(t, 3)).transpose());
            const CorotatedStress s = corotated_stress_from_gradient(model.displacement_gradient(d, t), lame);
            pattern.scatter_add(t, corotated_element_stiffness(shape, s, lame, tangent), reference);
        }
        model.assemble_stiffness_into(tangent, kept);
        ASSERT_EQ(kept.stiffness.nonZeros(), reference.nonZeros());
        const double scale = reference.coeffs().cwiseAbs().maxCoeff();
        const SparseMatrix difference = kept.stiffness - reference;
        EXPECT_LT(difference.coeffs().cwiseAbs().maxCoeff(), 1e-12 * scale)
            << static_cast<int>(tangent);
    }
    const VonMisesField reference = model.von_mises_stress(d);
    const VonMisesField from_states = model.von_mises_field(model.element_von_mises(kept));
    EXPECT_TRUE(from_states.element == reference.element);
    EXPECT_TRUE(from_states.nodal == reference.nodal);
    EXPECT_GT(reference.element.maxCoeff(), 0.0);
}

}  // namespace
}  // namespace corotational_model_test
}  // namespace bcid::fem
