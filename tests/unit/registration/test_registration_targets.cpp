// Targets as they come (issue 11): the paper's scenario 1 registered onto its target with
// defects (flipped, duplicated and missing triangles, fins on non-manifold edges), as a point
// cloud with normals, and as a view of half of it; figures against the clean target's.
#include <bcid/registration/registration.hpp>

#include <bcid/geometry/vertex_normals.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/simulation/direct_simulation.hpp>
#include <bcid/simulation/paper_scenarios.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

#include <iostream>
#include <numbers>

namespace bcid::registration {
namespace registration_targets_test {
namespace {

constexpr double kImperfectFactor = 1.5;   // the floor: within 1.5 times the clean figures
constexpr double kBalance = 1e-6;          // identified forces vs weight
constexpr double kMeanControlDistance = 1e-6;  // m, the floor for full surfaces
constexpr double kRotatedFactor = 1.1;     // the floor for rotated targets

struct Truth {
    simulation::SimulationScene scene;
    simulation::SimulationResult result;
    mesh::SurfaceMesh surface;  // as surface.stl stores it
};

const Truth& truth() {
    static const Truth t = [] {
        Truth out;
        out.scene = simulation::paper_scenario_one();
        out.result = simulation::run_simulation(out.scene);
        out.surface = mesh::extract_boundary(out.scene.mesh.tets, out.scene.mesh.num_nodes()).compact(out.result.solve.positions);
        out.surface.positions = out.surface.positions.cast<float>().cast<double>();
        return out;
    }();
    return t;
}

struct Outcome {
    RegistrationResult registered;
    double mean_error = 0.0;  // mean nodal von Mises relative error
};

Outcome register_onto(const mesh::SurfaceMesh& target, const MatX3& normals, const std::string& name,
                      const RegistrationOptions& options = {}) {
    const Truth& t = truth();
    RegistrationProblem p;
    p.source = t.scene.mesh;
    p.target = target;
    p.target_normals = normals;
    p.target_name = name;
    p.material = t.scene.material;
    p.gravity = t.scene.gravity;
    Outcome o;
    const Logger logger([&](LogLevel level, std::string_view message) {
        if (level == LogLevel::Warning) std::cout << "  warning: " << message << "\n";
    });
    o.registered = register_mesh(p, options, logger);
    const VecX& st = t.result.von_mises.nodal;
    o.mean_error = ((o.registered.von_mises.nodal - st).cwiseAbs().array() / st.array()).mean();
    std::cout << name << ": von Mises error mean " << 100 * o.mean_error << " %\n";
    return o;
}

const Outcome& clean() {
    static const Outcome o = register_onto(truth().surface, MatX3(), "clean");
    return o;
}

// The target as an exporter might write it: 1 % of the triangles reversed, 1 % written twice,
// 2 % missing (single-triangle holes), and three fins on existing edges, their third vertex off
// the surface.
mesh::SurfaceMesh imperfect(const mesh::SurfaceMesh& s) {
    std::vector<Eigen::RowVector3i> faces;
    MatX3 positions = s.positions;
    for (Index f = 0; f < s.num_faces(); ++f) {
        if (f % 50 == 25) continue;  // a hole
        Eigen::RowVector3i tri = s.faces.row(f);
        if (f % 100 == 7) std::swap(tri[1], tri[2]);  // reversed
        faces.push_back(tri);
        if (f % 100 == 61) faces.push_back(tri);  // written twice
    }
    for (int k = 0; k < 3; ++k) {
        const Index f = 200 + 300 * k;
        const Vec3 a = s.positions.row(s.faces(f, 0)), b = s.positions.row(s.faces(f, 1));
        positions.conservativeResize(positions.rows() + 1, 3);
        positions.row(positions.rows() - 1) = (0.5 * (a + b) + 0.001 * Vec3(0.3, 0.5, 0.8)).transpose();
        faces.emplace_back(static_cast<int>(s.faces(f, 0)), static_cast<int>(s.faces(f, 1)), static_cast<int>(positions.rows() - 1));
    }
    mesh::SurfaceMesh out{positions, MatX3i(static_cast<Index>(faces.size()), 3)};
    for (size_t k = 0; k < faces.size(); ++k) out.faces.row(static_cast<Index>(k)) = faces[k];
    return out;
}

void expect_sound(const Outcome& o, double max_mean_distance) {
    const Truth& t = truth();
    ASSERT_TRUE(o.registered.solve.converged) << o.registered.solve.message;
    EXPECT_LT((o.registered.resultant - Vec3(0, t.result.total_weight, 0)).norm(), kBalance * t.result.total_weight);
    EXPECT_LE(o.registered.mean_distance, max_mean_distance);
}

TEST(RegistrationTargets, AnImperfectSurfaceIsRepairedAndRegistersAsTheCleanOne) {
    const Outcome o = register_onto(imperfect(truth().surface), MatX3(), "imperfect.stl");
    expect_sound(o, kMeanControlDistance);
    EXPECT_FALSE(o.registered.warnings.empty());
    EXPECT_LE(o.mean_error, kImperfectFactor * clean().mean_error);
}

TEST(RegistrationTargets, APointCloudWithNormalsRegistersAsTheSurface) {
    const mesh::SurfaceMesh& s = truth().surface;
    const MatX3 normals = geometry::vertex_normals(s.positions, s.faces);
    const Outcome o = register_onto(mesh::SurfaceMesh{s.positions, MatX3i(0, 3)}, normals, "cloud.xyz");
    expect_sound(o, kMeanControlDistance);
    EXPECT_TRUE(o.registered.point_cloud);
    // Its sharp points come from the FE surface's creases (a cloud has no faces to tell them).
    EXPECT_GT(o.registered.sharp_points, 100);
    EXPECT_LE(o.mean_error, kImperfectFactor * clean().mean_error);
}

TEST(RegistrationTargets, APointCloudWithoutNormalsGetsThemEstimatedOutward) {
    const mesh::SurfaceMesh& s = truth().surface;
    const Outcome o = register_onto(mesh::SurfaceMesh{s.positions, MatX3i(0, 3)}, MatX3(), "cloud.xyz");
    // The points at the clamped ends' rims, which the approach leaves 0.3-0.7 mm (0.15-0.37
    // spacings) off the FE creases, take the creases' rows too (right angles reach further):
    // 2.75 % mean error and 1.7e-6 m mean distance while they did not.
    expect_sound(o, kMeanControlDistance);
    EXPECT_GT(o.registered.sharp_points, 100);
    EXPECT_LE(o.mean_error, kImperfectFactor * clean().mean_error);
    const MatX3 exact = geometry::vertex_normals(s.positions, s.faces);
    const MatX3& estimated = o.registered.control_points.normals;
    Index outward = 0;
    for (Index i = 0; i < exact.rows(); ++i) outward += estimated.row(i).dot(exact.row(i)) > 0.0 ? 1 : 0;
    EXPECT_EQ(outward, exact.rows());
}

TEST(RegistrationTargets, APartialViewHoldsOnlyWhereItHasData) {
    // The triangles facing (1, 1, 1): the top, one side and one end of the sagging beam.
    const mesh::SurfaceMesh& s = truth().surface;
    const std::vector<Vec3> normals = geometry::face_normals(s.positions, s.faces);
    std::vector<Index> kept;
    for (Index f = 0; f < s.num_faces(); ++f)
        if (normals[static_cast<size_t>(f)].dot(Vec3(1, 1, 1)) > 0.0) kept.push_back(f);
    mesh::SurfaceMesh partial{s.positions, MatX3i(static_cast<Index>(kept.size()), 3)};
    for (size_t k = 0; k < kept.size(); ++k) partial.faces.row(static_cast<Index>(k)) = s.faces.row(kept[k]);
    const Outcome o = register_onto(partial, MatX3(), "partial.stl");
    ASSERT_TRUE(o.registered.solve.converged) << o.registered.solve.message;
    EXPECT_GT(o.registered.rim_points, 0);
    EXPECT_LT(o.registered.target_points, s.num_vertices());
    // The rim's points are no control points.
    EXPECT_EQ(o.registered.control_points.positions.rows(), o.registered.target_points - o.registered.rim_points);
    // No identified force on the unobserved bottom face, away from the held ends.
    const MatX3& X = truth().scene.mesh.rest_positions;
    double unobserved = 0.0, total = o.registered.forces.force.rowwise().norm().sum();
    for (Index i = 0; i < X.rows(); ++i)
        if (X(i, 1) < 1e-9 && X(i, 2) > 0.01 && X(i, 2) < 0.05) unobserved += o.registered.forces.force.row(i).norm();
    EXPECT_LT(unobserved, 0.01 * total);
}

// The beam is box-like: eight poses of the target fit the source as well, and only one of them
// puts the sag along gravity. Registered from each, the least potential energy finds it.
TEST(RegistrationTargets, AStrideThatLeavesOnlyRimPointsHasNoControlPointsAndSaysSo) {
    // The surface without its end face at z = 0.06 (open there), its first vertex moved to that
    // rim, and a stride that keeps the first vertex alone: no control point is left.
    const mesh::SurfaceMesh& s = truth().surface;
    const double end = s.positions.col(2).maxCoeff() - 1e-4;
    std::vector<Index> kept;
    for (Index f = 0; f < s.num_faces(); ++f) {
        bool on_end = true;
        for (int a = 0; a < 3; ++a) on_end = on_end && s.positions(s.faces(f, a), 2) > end;
        if (!on_end) kept.push_back(f);
    }
    mesh::SurfaceMesh open{s.positions, MatX3i(static_cast<Index>(kept.size()), 3)};
    for (size_t k = 0; k < kept.size(); ++k) open.faces.row(static_cast<Index>(k)) = s.faces.row(kept[k]);
    Index rim = -1;
    for (Index f = 0; f < open.num_faces() && rim < 0; ++f)
        for (int a = 0; a < 3; ++a)
            if (open.positions(open.faces(f, a), 2) > end) rim = open.faces(f, a);
    ASSERT_GE(rim, 0);
    open.positions.row(0).swap(open.positions.row(rim));
    for (Index f = 0; f < open.num_faces(); ++f)
        for (int a = 0; a < 3; ++a)
            open.faces(f, a) = open.faces(f, a) == 0 ? rim : open.faces(f, a) == rim ? 0 : open.faces(f, a);
    RegistrationOptions exact_options;
    exact_options.control_stride = 1000000;
    const Outcome exact = register_onto(open, MatX3(), "open.stl", exact_options);
    ASSERT_TRUE(exact.registered.solve.converged) << exact.registered.solve.message;
    ASSERT_EQ(exact.registered.control_points.positions.rows(), 0);
    EXPECT_TRUE(std::any_of(exact.registered.warnings.begin(), exact.registered.warnings.end(),
                            [](const std::string& w) { return w.find("no control points") != std::string::npos; }));
    // The regularised mode weighs the points' forces: with none it says so (it crashed on their
    // empty mean).
    RegistrationOptions regularised = exact_options;
    regularised.identification = Identification::Regularised;
    regularised.noise_level = 1e-5;
    try {
        register_onto(open, MatX3(), "open.stl", regularised);
        ADD_FAILURE() << "the regularised mode ran without control points";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("no control points"), std::string::npos) << e.what();
    }
}

TEST(RegistrationTargets, ARotatedTargetOfTheSymmetricBeamFindsItsPoseByEnergy) {
    const mesh::SurfaceMesh& s = truth().surface;
    const Vec3 centroid = s.positions.colwise().mean().transpose();
    RigidTransform turn;
    turn.rotation = Eigen::AngleAxisd(120.0 * std::numbers::pi / 180.0, Vec3(1, -2, 0.5).normalized()).toRotationMatrix();
    turn.translation = centroid - turn.rotation * centroid + Vec3(0.01, -0.02, 0.005);
    RegistrationOptions options;
    options.align = true;
    const Outcome o = register_onto(mesh::SurfaceMesh{turn.apply(s.positions), s.faces}, MatX3(), "rotated.stl", options);
    expect_sound(o, kMeanControlDistance);
    ASSERT_TRUE(o.registered.alignment);
    EXPECT_GT(o.registered.tied_poses.size(), 1u);
    // The pose kept undoes the turn (up to the 1.5 degrees by which a rigid fit of the sagging
    // beam tilts; the other poses are 90 degrees or more away), and the others cost more energy.
    EXPECT_LT(o.registered.alignment->transform.after(turn).angle_deg(), 5.0);
    for (size_t k = 0; k < o.registered.tied_poses.size(); ++k)
        if (static_cast<Index>(k) != o.registered.chosen_pose && o.registered.tied_poses[k].converged) {
            EXPECT_GT(o.registered.tied_poses[k].potential_energy, o.registered.potential_energy);
        }
    EXPECT_LE(o.mean_error, kRotatedFactor * clean().mean_error);
}

}  // namespace
}  // namespace registration_targets_test
}  // namespace bcid::registration
