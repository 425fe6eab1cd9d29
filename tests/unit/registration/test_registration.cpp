#include <bcid/registration/registration.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/mesh/extract_boundary.hpp>

#include <gtest/gtest.h>

#include <limits>
#include <string>

namespace bcid::registration {
namespace {

constexpr double kForceTol = 1e-9;  // N, for a body that needs no force

RegistrationProblem beam_problem(const Vec3& gravity) {
    RegistrationProblem p;
    p.source = mesh::make_beam({3, 3, 7}, Vec3(0.01, 0.01, 0.06));
    p.target = mesh::extract_boundary(p.source.tets, p.source.num_nodes()).compact(p.source.rest_positions);
    p.material = fem::Material{5000.0, 0.45, 1000.0};
    p.gravity = gravity;
    return p;
}

TEST(Registration, OntoItsOwnSurfaceWithoutGravityNothingMoves) {
    const RegistrationResult r = register_mesh(beam_problem(Vec3::Zero()), {});
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    EXPECT_LT(r.displacement.cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(r.forces.force.cwiseAbs().maxCoeff(), kForceTol);
    EXPECT_TRUE(r.regions.empty());
    EXPECT_LT(r.max_distance, 1e-12);
}

// A target whose triangles all face inwards is turned outwards (with a warning), so it registers
// as the same surface would; without that, no face is compatible with the FE surface normals.
TEST(Registration, InwardFacingTargetIsTurnedOutwards) {
    RegistrationProblem p = beam_problem(Vec3(0, -9.81, 0));
    const RegistrationResult outward = register_mesh(p, {});
    p.target.faces.col(1).swap(p.target.faces.col(2));
    int warnings = 0;
    const Logger logger([&](LogLevel level, std::string_view message) {
        if (level == LogLevel::Warning && message.find("face inwards") != std::string_view::npos) ++warnings;
    });
    const RegistrationResult inward = register_mesh(p, {}, logger);
    ASSERT_TRUE(outward.solve.converged && inward.solve.converged) << inward.solve.message;
    EXPECT_EQ(warnings, 1);
    EXPECT_LT((inward.displacement - outward.displacement).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((inward.resultant - outward.resultant).norm(), 1e-12);
}

TEST(Registration, OntoATranslatedCopyTheBodyFollowsWithoutForce) {
    RegistrationProblem p = beam_problem(Vec3::Zero());
    const Vec3 shift(0.0003, -0.0002, 0.0004);
    p.target.positions.rowwise() += shift.transpose();
    const RegistrationResult r = register_mesh(p, {});
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    for (Index i = 0; i < r.displacement.rows(); ++i)
        EXPECT_LT((Vec3(r.displacement.row(i)) - shift).norm(), 1e-9);
    EXPECT_LT(r.forces.force.cwiseAbs().maxCoeff(), kForceTol);
}

TEST(Registration, WithGravityTheForcesOnlyCarryTheWeight) {
    const RegistrationResult r = register_mesh(beam_problem(Vec3(0, -9.81, 0)), {});
    ASSERT_TRUE(r.solve.converged) << r.solve.message;
    EXPECT_LT((r.resultant - Vec3(0, r.weight, 0)).norm(), 1e-9 * r.weight);
    EXPECT_LT(r.mean_distance, 1e-9);
}

// Each control point's force is its share of the solve's own rows: summed over the points it is
// the resultant of the binding rows' multipliers, J_b^T lambda_b (the rows that the solve froze
// on, which a re-binding at the result may lay out otherwise: with a stride or a coarser target,
// uncovered nodes' rows then changed count and every point's force was written as zero).
void expect_point_forces_are_the_rows_share(const RegistrationResult& r, const std::string& what) {
    ASSERT_TRUE(r.solve.converged) << what << ": " << r.solve.message;
    const Index nb = static_cast<Index>(r.point_rows.size());
    ASSERT_GT(nb, 0) << what;
    ASSERT_LE(nb, r.solve.lambda.size()) << what;
    const VecX nodal = r.solve.constraints.jacobian.topRows(nb).transpose() * r.solve.lambda.head(nb);
    Vec3 rows_resultant = Vec3::Zero();
    for (Index v = 0; v < nodal.size() / 3; ++v) rows_resultant += nodal.segment<3>(3 * v);
    const Vec3 points_resultant = r.point_force.colwise().sum().transpose();
    EXPECT_GT(rows_resultant.norm(), 1e-3 * r.weight) << what;
    EXPECT_LT((points_resultant - rows_resultant).norm(), 1e-9 * r.weight) << what << ": points "
        << points_resultant.transpose() << ", rows " << rows_resultant.transpose();
    EXPECT_NEAR(r.point_lambda.sum(), r.solve.lambda.head(nb).sum(), 1e-9 * r.weight) << what;
}

TEST(Registration, PointForcesAreTheSolvesRowsWithAStrideOrACoarseTarget) {
    RegistrationProblem p;
    p.source = mesh::make_beam({4, 4, 12}, Vec3(0.01, 0.01, 0.06));
    p.material = fem::Material{5000.0, 0.45, 1000.0};
    p.gravity = Vec3(0, -9.81, 0);
    p.target = mesh::extract_boundary(p.source.tets, p.source.num_nodes()).compact(p.source.rest_positions);
    for (const Index stride : {1, 2, 4}) {
        RegistrationOptions o;
        o.control_stride = stride;
        expect_point_forces_are_the_rows_share(register_mesh(p, o), fmt::format("stride {}", stride));
    }
    const mesh::TetMesh coarse = mesh::make_beam({3, 3, 5}, Vec3(0.01, 0.01, 0.06));
    p.target = mesh::extract_boundary(coarse.tets, coarse.num_nodes()).compact(coarse.rest_positions);
    expect_point_forces_are_the_rows_share(register_mesh(p, {}), "a coarser target");
}

TEST(Registration, BadInputGivesClearErrors) {
    const auto expect_error = [](const RegistrationProblem& p, const RegistrationOptions& o,
                                 const std::string& needle) {
        try {
            register_mesh(p, o);
            FAIL() << "no error for " << needle;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    RegistrationProblem far = beam_problem(Vec3::Zero());
    far.target_name = "far.stl";
    far.target.positions.rowwise() += Eigen::RowVector3d(1.0, 0.0, 0.0);
    expect_error(far, {}, "does not overlap");
    RegistrationOptions align;
    align.align = true;
    EXPECT_NO_THROW(register_mesh(far, align));

    RegistrationProblem few = beam_problem(Vec3::Zero());
    few.target_name = "few.xyz";
    few.target.positions.conservativeResize(5, 3);
    few.target.faces.resize(0, 3);
    expect_error(few, {}, "few.xyz: 5 points, too few");

    RegistrationProblem nan = beam_problem(Vec3::Zero());
    nan.target_name = "nan.stl";
    nan.target.positions(3, 1) = std::numeric_limits<double>::quiet_NaN();
    expect_error(nan, {}, "nan.stl");

    RegistrationProblem units = beam_problem(Vec3::Zero());
    units.target_name = "mm.stl";
    units.target.positions *= 1000.0;  // the same surface in millimetres read as metres
    expect_error(units, {}, "different length units");
}

}  // namespace
}  // namespace bcid::registration
