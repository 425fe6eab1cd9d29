// The method's own limit on the paper's beam: every FE surface node bound to its TRUE position
// (ideal correspondences, which a registration never has), held only along the directions the
// sharp-feature rule gives its target vertex (else along the target's vertex normal), under
// gravity and nothing else. Issue 5's study of this limit used linear elasticity; here it is
// reproduced in linear elasticity and measured in the co-rotational model the registration
// uses, and the registration is checked to reach that limit. The ideal rows are the
// registration's rows with the right correspondences; the registration may still land slightly
// either side of them (its points slide on the PN surface and take its normals there).
#include <bcid/registration/registration.hpp>

#include <bcid/geometry/vertex_normals.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/simulation/direct_simulation.hpp>
#include <bcid/simulation/paper_scenarios.hpp>

#include <Eigen/SparseLU>
#include <gtest/gtest.h>

#include <iostream>

namespace bcid::registration {
namespace {

constexpr double kStudyTolerance = 0.10;  // of each figure of the issue's study
constexpr double kMeanReach = 1.05;       // the registration's mean within 5 % of the bound's
constexpr double kMaxReach = 1.02;        // and its max within 2 %
constexpr double kS1MaxFloor = 0.146;     // issue 5's floor for scenario 1's max

struct NodeRow {
    Index node;
    Vec3 direction;
    Vec3 target;  // the node's true position
};

struct ErrorFigures {
    double mean = 0.0, max = 0.0;
};

ErrorFigures errors(const VecX& truth, const VecX& estimate) {
    const VecX e = ((estimate - truth).cwiseAbs().array() / truth.array()).matrix();
    return {e.mean(), e.maxCoeff()};
}

// The rows of ideal binding for the true positions `x_true` under `rule` (45 degrees).
std::vector<NodeRow> ideal_rows(const mesh::TetMesh& mesh, const MatX3& x_true, SharpRule rule) {
    const mesh::BoundarySurface boundary = mesh::extract_boundary(mesh.tets, mesh.num_nodes());
    const mesh::SurfaceMesh target = boundary.compact(x_true);
    SharpFeatureOptions sharp;
    sharp.rule = rule;
    const auto directions = sharp_feature_directions(target, sharp);
    const MatX3 normals = geometry::vertex_normals(target.positions, target.faces);
    std::vector<NodeRow> rows;
    for (Index k = 0; k < boundary.nodes.size(); ++k) {
        const Index node = boundary.nodes[k];
        std::vector<Vec3> d = directions[static_cast<size_t>(k)];
        if (rule == SharpRule::VertexNormal || d.empty()) d = {Vec3(normals.row(k))};
        for (const Vec3& n : d) rows.push_back({node, n, Vec3(x_true.row(node))});
    }
    return rows;
}

// Co-rotational equilibrium under gravity with the rows n . (x_node - target) = 0.
MatX3 corotational_solve(const simulation::SimulationScene& s, const std::vector<NodeRow>& rows) {
    const fem::CorotationalModel model(s.mesh, s.material);
    const auto row_set = [&](const MatX3& x, const VecX&) {
        constraints::ConstraintSetBuilder builder(model.num_dofs());
        for (const NodeRow& r : rows)
            builder.add_node_row(r.node, r.direction, r.direction.dot(Vec3(x.row(r.node)) - r.target),
                                 constraints::ConstraintKind::Bilateral);
        return builder.build();
    };
    const solver::StaticResult result =
        solver::solve_static(model, model.gravity_forces(s.gravity), row_set, s.solver);
    EXPECT_TRUE(result.converged) << result.message;
    return result.displacements;
}

// Linear elasticity (the rest stiffness) under gravity with rows n . u_node = rhs: one sparse
// KKT solve.
MatX3 linear_solve(const fem::CorotationalModel& model, const Vec3& gravity,
                   const std::vector<std::pair<Index, Vec3>>& rows, const std::vector<double>& rhs) {
    const SparseMatrix K = model.linear_stiffness();
    const Index n = model.num_dofs(), m = static_cast<Index>(rows.size());
    std::vector<Eigen::Triplet<double>> entries;
    for (int k = 0; k < K.outerSize(); ++k)
        for (SparseMatrix::InnerIterator it(K, k); it; ++it) entries.emplace_back(it.row(), it.col(), it.value());
    VecX b = VecX::Zero(n + m);
    b.head(n) = model.gravity_forces(gravity);
    for (Index r = 0; r < m; ++r) {
        const auto& [node, d] = rows[static_cast<size_t>(r)];
        for (int c = 0; c < 3; ++c) {
            entries.emplace_back(n + r, 3 * node + c, d[c]);
            entries.emplace_back(3 * node + c, n + r, d[c]);
        }
        b[n + r] = rhs[static_cast<size_t>(r)];
    }
    SparseMatrix kkt(n + m, n + m);
    kkt.setFromTriplets(entries.begin(), entries.end());
    Eigen::SparseLU<SparseMatrix> lu(kkt);
    EXPECT_EQ(lu.info(), Eigen::Success);
    const VecX solution = lu.solve(b);
    MatX3 u(model.num_nodes(), 3);
    for (Index i = 0; i < u.rows(); ++i) u.row(i) = solution.segment<3>(3 * i).transpose();
    return u;
}

const char* name(SharpRule rule) {
    return rule == SharpRule::FaceNormals ? "face normals" : rule == SharpRule::Hold ? "hold" : "vertex normal";
}

// Issue 5's study, linear elasticity, scenario 1: face normals mean 0.57 % / max 10.4 %, sharp
// vertices held 0.28 % / 4.0 %. Reproduced within 10 % of each figure (the study's mesh split and
// normals are not given exactly), which validates the harness used below.
TEST(IdealBinding, LinearElasticityReproducesTheIssuesStudy) {
    const simulation::SimulationScene s = simulation::paper_scenario_one();
    const simulation::SimulationResult corotational_truth = simulation::run_simulation(s);
    ASSERT_TRUE(corotational_truth.solve.converged);
    const fem::CorotationalModel model(s.mesh, s.material);
    std::vector<std::pair<Index, Vec3>> fixed;
    for (Index i = 0; i < model.num_nodes(); ++i)
        if (corotational_truth.constraint_kind[i] == static_cast<int>(simulation::NodeConstraintKind::Fixed))
            for (int c = 0; c < 3; ++c) fixed.emplace_back(i, Vec3::Unit(c));
    const MatX3 u_truth = linear_solve(model, s.gravity, fixed, std::vector<double>(fixed.size(), 0.0));
    const VecX truth = model.von_mises_stress(u_truth).nodal;
    const MatX3 x_truth = model.rest_positions() + u_truth;

    const std::pair<SharpRule, ErrorFigures> study[] = {{SharpRule::FaceNormals, {0.0057, 0.104}},
                                                        {SharpRule::Hold, {0.0028, 0.040}}};
    for (const auto& [rule, expected] : study) {
        std::vector<std::pair<Index, Vec3>> rows;
        std::vector<double> rhs;
        for (const NodeRow& r : ideal_rows(s.mesh, x_truth, rule)) {
            rows.emplace_back(r.node, r.direction);
            rhs.push_back(r.direction.dot(Vec3(u_truth.row(r.node))));
        }
        const ErrorFigures e = errors(truth, model.von_mises_stress(linear_solve(model, s.gravity, rows, rhs)).nodal);
        std::cout << "linear, ideal binding, " << name(rule) << ": mean " << 100 * e.mean << " %, max "
                  << 100 * e.max << " %\n";
        EXPECT_NEAR(e.mean, expected.mean, kStudyTolerance * expected.mean) << name(rule);
        EXPECT_NEAR(e.max, expected.max, kStudyTolerance * expected.max) << name(rule);
    }
}

struct CorotationalBound {
    simulation::SimulationResult truth;
    ErrorFigures face_normals, hold;
};

CorotationalBound corotational_bound(const simulation::SimulationScene& s) {
    CorotationalBound b;
    b.truth = simulation::run_simulation(s);
    EXPECT_TRUE(b.truth.solve.converged);
    const fem::CorotationalModel model(s.mesh, s.material);
    const auto figures = [&](SharpRule rule) {
        const MatX3 u = corotational_solve(s, ideal_rows(s.mesh, b.truth.solve.positions, rule));
        return errors(b.truth.von_mises.nodal, model.von_mises_stress(u).nodal);
    };
    b.face_normals = figures(SharpRule::FaceNormals);
    b.hold = figures(SharpRule::Hold);
    return b;
}

// The registration (which knows no correspondences) against the same rows with the true
// correspondences, both co-rotational: it reaches the bound to within 5 % of the mean and 2 % of
// the max. The bound itself lies above issue 5's 14.6 % floor for scenario 1's max: with sliding
// rows along the face normals, no registration of this model can meet it; the check below says
// so and fails when that changes (then DISABLED_OneMaxErrorReachesThePapersFigure should pass).
TEST(IdealBinding, RegistrationReachesTheCorotationalBound) {
    for (const bool scenario_two : {false, true}) {
        const simulation::SimulationScene s =
            scenario_two ? simulation::paper_scenario_two() : simulation::paper_scenario_one();
        const CorotationalBound bound = corotational_bound(s);
        RegistrationProblem p;
        p.source = s.mesh;
        p.target = mesh::extract_boundary(s.mesh.tets, s.mesh.num_nodes()).compact(bound.truth.solve.positions);
        p.target.positions = p.target.positions.cast<float>().cast<double>();  // as surface.stl
        p.material = s.material;
        p.gravity = s.gravity;
        const RegistrationResult r = register_mesh(p, {});
        ASSERT_TRUE(r.solve.converged) << r.solve.message;
        const ErrorFigures reg = errors(bound.truth.von_mises.nodal, r.von_mises.nodal);
        std::cout << "scenario " << (scenario_two ? 2 : 1) << ", co-rotational, ideal binding: face normals mean "
                  << 100 * bound.face_normals.mean << " %, max " << 100 * bound.face_normals.max << " %; hold mean "
                  << 100 * bound.hold.mean << " %, max " << 100 * bound.hold.max << " %; registration mean "
                  << 100 * reg.mean << " %, max " << 100 * reg.max << " %\n";
        EXPECT_LE(reg.mean, kMeanReach * bound.face_normals.mean);
        EXPECT_LE(reg.max, kMaxReach * bound.face_normals.max);
        // Holding sharp vertices in all directions would be tighter, but needs correspondences
        // along the edges that a target surface does not carry.
        EXPECT_LT(bound.hold.max, bound.face_normals.max);
        if (!scenario_two) {
            EXPECT_GT(bound.face_normals.max, kS1MaxFloor);
        }
    }
}

}  // namespace
}  // namespace bcid::registration
