// Global rigid alignment: rotated copies of the SOFA liver and of the paper's beam align back
// from any angle up to 180 degrees, so do point clouds of another triangulation, partial views
// and deformed targets; symmetric poses, far results and the iteration cap are reported.
#include <bcid/registration/rigid_alignment.hpp>

#include <bcid/source_tree.hpp>
#include <bcid/core/error.hpp>
#include <bcid/geometry/rotation_samples.hpp>
#include <bcid/geometry/vertex_normals.hpp>
#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/mesh/io/read_surface.hpp>
#include <bcid/registration/rigid_icp.hpp>
#include <bcid/simulation/paper_scenarios.hpp>

#include "support/surface_meshes.hpp"

#include <gtest/gtest.h>

#include <tbb/global_control.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <numbers>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace bcid::registration {
namespace rigid_alignment_test {
namespace {

namespace fs = std::filesystem;

// A rigid copy aligns to rounding: rotation error (degrees) and centroid error (fraction of the
// size).
constexpr double kExactRotationDeg = 1e-6;
constexpr double kExactTranslation = 1e-8;
// Another triangulation of the surface (liver-smooth onto liver), whole or in part, or a
// deformed target: the best rigid fit is itself off the motion that made the target by about
// a degree (measured: 0.68 degrees, 0.8 % for the point cloud; up to 1.5 degrees, 1.0 % for the
// partial views).
constexpr double kApproximateRotationDeg = 2.5;
constexpr double kApproximateTranslation = 0.015;

fs::path sofa_dir() {
    const char* env = std::getenv("BCID_DATA_DIR");
    return fs::path(env && *env ? env : config::kSharedDataDir) / "sofa";
}

// The used vertices of a surface, renumbered (liver.obj also lists the 42 inner nodes of
// liver.msh, which lie off its surface).
mesh::SurfaceMesh without_unused_vertices(const mesh::SurfaceMesh& s) {
    std::vector<int> id(static_cast<size_t>(s.num_vertices()), -1);
    int n = 0;
    mesh::SurfaceMesh out;
    out.faces.resize(s.num_faces(), 3);
    for (Index f = 0; f < s.num_faces(); ++f)
        for (int a = 0; a < 3; ++a) {
            int& k = id[static_cast<size_t>(s.faces(f, a))];
            if (k < 0) k = n++;
            out.faces(f, a) = k;
        }
    out.positions.resize(n, 3);
    for (Index i = 0; i < s.num_vertices(); ++i)
        if (id[static_cast<size_t>(i)] >= 0)
            out.positions.row(id[static_cast<size_t>(i)]) = s.positions.row(i);
    return out;
}

std::optional<mesh::SurfaceMesh> sofa_surface(const std::string& name) {
    const fs::path path = sofa_dir() / name;
    if (!fs::exists(path)) return std::nullopt;
    return without_unused_vertices(mesh::io::read_surface(path, LengthUnit::Centimetre));
}

mesh::SurfaceMesh beam_surface() {
    const mesh::TetMesh m = mesh::make_paper_beam();
    return mesh::extract_boundary(m.tets, m.num_nodes()).compact(m.rest_positions);
}

double diagonal(const MatX3& p) {
    return (p.colwise().maxCoeff() - p.colwise().minCoeff()).norm();
}

// Rotation by angle_deg about `axis` through the centroid of `points`, then a shift by a fifth
// of their size.
RigidTransform motion_of(const MatX3& points, double angle_deg, const Vec3& axis) {
    const Vec3 c = points.colwise().mean().transpose();
    const Mat3 r = Eigen::AngleAxisd(angle_deg * std::numbers::pi / 180.0, axis.normalized())
                       .toRotationMatrix();
    return {r, c - r * c + 0.2 * diagonal(points) * Vec3(0.6, -0.3, 0.74)};
}

// How far `found` is from `expected` (both moving a target onto `source`): found after the
// inverse of expected should be the identity or one of the source's symmetries (rotations about
// its centroid). The smallest angle (degrees) to one of them and the shift of the centroid
// (fraction of the size).
struct PoseError {
    double rotation_deg = 180.0;
    double translation = 0.0;
};
PoseError pose_error(const RigidTransform& found, const RigidTransform& expected,
                     const mesh::SurfaceMesh& source,
                     const std::vector<Mat3>& symmetries = {Mat3::Identity()}) {
    const RigidTransform e = found.after(expected.inverse());
    PoseError out;
    for (const Mat3& s : symmetries)
        out.rotation_deg = std::min(out.rotation_deg, rotation_distance_deg(s, e.rotation));
    const Vec3 c = source.positions.colwise().mean().transpose();
    out.translation = (e.apply(c) - c).norm() / diagonal(source.positions);
    return out;
}

// The eight rotations mapping a square-section box along z onto itself.
std::vector<Mat3> square_beam_symmetries() {
    std::vector<Mat3> out;
    for (const Mat3& m : geometry::cube_rotations())
        if (std::abs(m(2, 2)) == 1.0) out.push_back(m);
    return out;
}

// The vertices of the faces of `s` whose normal n has n . view > min_cosine: what a camera on
// the `view` side sees (without occlusion, enough for these convex-ish shapes).
MatX3 seen_from(const mesh::SurfaceMesh& s, const Vec3& view, double min_cosine = 0.0) {
    const std::vector<Vec3> normals = geometry::face_normals(s.positions, s.faces);
    std::vector<bool> seen(static_cast<size_t>(s.num_vertices()), false);
    for (Index f = 0; f < s.num_faces(); ++f)
        if (normals[static_cast<size_t>(f)].dot(view.normalized()) > min_cosine)
            for (int a = 0; a < 3; ++a) seen[static_cast<size_t>(s.faces(f, a))] = true;
    MatX3 out(std::count(seen.begin(), seen.end(), true), 3);
    for (Index i = 0, k = 0; i < s.num_vertices(); ++i)
        if (seen[static_cast<size_t>(i)]) out.row(k++) = s.positions.row(i);
    return out;
}

// The beam bent in y, ends held: y -= sag (1 - u^2), u = -1 .. 1 along its length (z).
MatX3 sagged(const MatX3& p, double sag) {
    const double lo = p.col(2).minCoeff(), hi = p.col(2).maxCoeff();
    MatX3 out = p;
    for (Index i = 0; i < p.rows(); ++i) {
        const double u = (2.0 * p(i, 2) - lo - hi) / (hi - lo);
        out(i, 1) -= sag * (1.0 - u * u);
    }
    return out;
}

// --- Rotated copies, every angle up to 180 degrees about several axes -------------------------

enum class Shape { Liver, Beam };

struct RotationCase {
    Shape shape;
    double angle_deg;
    Vec3 axis;
    friend void PrintTo(const RotationCase& c, std::ostream* os) {
        *os << (c.shape == Shape::Liver ? "liver" : "beam") << " " << c.angle_deg << " deg about ("
            << c.axis.transpose() << ")";
    }
};

class RigidAlignmentRotation : public ::testing::TestWithParam<RotationCase> {
protected:
    static void SetUpTestSuite() {
        s_liver = sofa_surface("liver.obj");
        s_beam = beam_surface();
    }
    static std::optional<mesh::SurfaceMesh> s_liver;
    static mesh::SurfaceMesh s_beam;
};
std::optional<mesh::SurfaceMesh> RigidAlignmentRotation::s_liver;
mesh::SurfaceMesh RigidAlignmentRotation::s_beam;

// The former centroid-only start (point-to-point ICP from the centroids, identity rotation) fails
// from 90 degrees on: the liver rotated by 120 degrees about x ended at its cap of 100
// iterations 139 degrees off, RMS 6.05 mm; the beam rotated by 120 degrees about (1, 1, 1)
// stopped in a wrong pose 90 degrees off after 2 iterations, RMS 14.5 mm.
TEST_P(RigidAlignmentRotation, AlignsBack) {
    const RotationCase& c = GetParam();
    if (c.shape == Shape::Liver && !s_liver)
        GTEST_SKIP() << "shared SOFA data not found in " << sofa_dir();
    const mesh::SurfaceMesh& source = c.shape == Shape::Liver ? *s_liver : s_beam;
    const RigidTransform motion = motion_of(source.positions, c.angle_deg, c.axis);
    const AlignmentResult r = align_rigidly(motion.apply(source.positions), source);
    const PoseError e = c.shape == Shape::Liver ? pose_error(r.transform, motion.inverse(), source)
                                                : pose_error(r.transform, motion.inverse(), source,
                                                             square_beam_symmetries());
    EXPECT_LT(e.rotation_deg, kExactRotationDeg);
    EXPECT_LT(e.translation, kExactTranslation);
    EXPECT_LT(r.rms_distance, kExactTranslation * r.size);
    EXPECT_GT(r.initial_rms_distance, 0.05 * r.size);
    EXPECT_TRUE(r.converged);
    EXPECT_FALSE(r.far);
}

std::vector<RotationCase> rotation_cases() {
    std::vector<RotationCase> out;
    for (const Shape shape : {Shape::Liver, Shape::Beam})
        for (const double angle : {30.0, 90.0, 120.0, 150.0, 180.0})
            for (const Vec3& axis :
                 {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 1, 1), Vec3(1, -2, 0.5)})
                out.push_back({shape, angle, axis});
    return out;
}
INSTANTIATE_TEST_SUITE_P(RigidAlignment, RigidAlignmentRotation,
                         ::testing::ValuesIn(rotation_cases()));

// --- Targets that are not the source's own surface ----------------------------------------------

class RigidAlignment : public ::testing::Test {
protected:
    void SetUp() override {
        m_liver = sofa_surface("liver.obj");
        m_smooth = sofa_surface("liver-smooth.obj");
        if (!m_liver || !m_smooth) GTEST_SKIP() << "shared SOFA data not found in " << sofa_dir();
    }
    std::optional<mesh::SurfaceMesh> m_liver, m_smooth;
};

// The vertices of the smooth liver (2194, another triangulation of a smoothed shape) without
// faces align onto the coarse liver (139 vertices).
TEST_F(RigidAlignment, PointCloudOfAnotherTriangulationAligns) {
    for (const double angle : {120.0, 180.0})
        for (const Vec3& axis : {Vec3(0, 1, 0), Vec3(1, -2, 0.5)}) {
            const RigidTransform motion = motion_of(m_smooth->positions, angle, axis);
            const AlignmentResult r = align_rigidly(motion.apply(m_smooth->positions), *m_liver);
            const PoseError e = pose_error(r.transform, motion.inverse(), *m_liver);
            EXPECT_LT(e.rotation_deg, kApproximateRotationDeg)
                << angle << " deg about " << axis.transpose();
            EXPECT_LT(e.translation, kApproximateTranslation)
                << angle << " deg about " << axis.transpose();
            EXPECT_TRUE(r.converged);
            EXPECT_FALSE(r.far);
        }
}

// The half of the rotated smooth liver facing a viewer (its principal axes are not the whole
// liver's, its centroid is off the source's) aligns, from six viewing directions; so does the
// third of it within 60 degrees of the view.
TEST_F(RigidAlignment, PartialViewAligns) {
    for (const double angle : {120.0, 180.0})
        for (const Vec3& view : {Vec3(0.3, 0.2, 1), Vec3(1, 0, 0), Vec3(0, -1, 0), Vec3(-1, 1, 0),
                                 Vec3(0, 0.2, -1), Vec3(0.5, 1, -0.5)})
            for (const double min_cosine : {0.0, 0.5}) {
                const RigidTransform motion =
                    motion_of(m_smooth->positions, angle, Vec3(1, -2, 0.5));
                const MatX3 seen = seen_from({motion.apply(m_smooth->positions), m_smooth->faces},
                                             view, min_cosine);
                const AlignmentResult r = align_rigidly(seen, *m_liver);
                const PoseError e = pose_error(r.transform, motion.inverse(), *m_liver);
                EXPECT_LT(e.rotation_deg, kApproximateRotationDeg)
                    << angle << " deg, view " << view.transpose() << ", min cosine " << min_cosine;
                EXPECT_LT(e.translation, kApproximateTranslation)
                    << angle << " deg, view " << view.transpose();
                EXPECT_FALSE(r.far);
            }
}

// The half of the rotated beam facing a viewer aligns onto the beam (to one of its symmetric
// poses), exactly.
TEST(RigidAlignmentBeam, PartialViewAligns) {
    const mesh::SurfaceMesh beam = beam_surface();
    for (const double angle : {120.0, 180.0}) {
        const RigidTransform motion = motion_of(beam.positions, angle, Vec3(1, 1, 1));
        const MatX3 seen = seen_from({motion.apply(beam.positions), beam.faces}, Vec3(0.3, 0.2, 1));
        const AlignmentResult r = align_rigidly(seen, beam);
        const PoseError e =
            pose_error(r.transform, motion.inverse(), beam, square_beam_symmetries());
        EXPECT_LT(e.rotation_deg, kExactRotationDeg) << angle;
        EXPECT_LT(e.translation, kExactTranslation) << angle;
    }
}

// A straight box is symmetric under eight rotations, so a target rotated by one of them fits
// equally well both ways and no geometric criterion can tell. A source that is itself slightly
// bent (as an organ imaged under gravity; here by 1 mm) has one true pose up to its end-for-end
// symmetry: the beam sagged by 4 mm and turned by 180 degrees about its long axis, so that it
// sags upwards, is turned back, its sag then along the source's, where it fits as the unturned
// target does; left as given, with the sags opposed, the best fit is 1.5 times as far.
TEST(RigidAlignmentBeam, DeformedTargetTakesTheTruePoseNotTheFlippedOne) {
    mesh::SurfaceMesh source = beam_surface();
    const MatX3 straight = source.positions;
    source.positions = sagged(straight, 0.001);
    const MatX3 deformed = sagged(straight, 0.004);
    const AlignmentResult unturned = align_rigidly(deformed, source);
    // The bent source keeps one symmetry: the half-turn about y (end for end).
    const std::vector<Mat3> symmetries = {
        Mat3::Identity(), Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitY()).toRotationMatrix()};
    geometry::PnSurfaceOptions flat;
    flat.kind = geometry::SurfaceKind::Flat;
    const geometry::PnSurface surface(source.positions, source.faces, flat);
    for (const Vec3& offset : {Vec3(0.003, -0.002, 0.004), Vec3(-0.004, 0.001, -0.006)}) {
        const Vec3 c = deformed.colwise().mean().transpose();
        const Mat3 turn = Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitZ()).toRotationMatrix();
        const RigidTransform motion{turn, c - turn * c + offset};
        const MatX3 target = motion.apply(deformed);
        const AlignmentResult r = align_rigidly(target, source);
        const PoseError e =
            pose_error(r.transform, unturned.transform.after(motion.inverse()), source, symmetries);
        EXPECT_LT(e.rotation_deg, kApproximateRotationDeg);
        EXPECT_LT(e.translation, kApproximateTranslation);
        EXPECT_NEAR(r.rms_distance, unturned.rms_distance, kTiedFraction * r.rms_distance);
        const Vec3 shift =
            (source.positions.colwise().mean() - target.colwise().mean()).transpose();
        const IcpResult flipped =
            refine_rigidly(target, surface, {Mat3::Identity(), shift}, r.size);
        EXPECT_GT(flipped.rms, 1.5 * r.rms_distance)
            << r.rms_distance << " m vs " << flipped.rms << " m";
    }
}

// A bar 10 cm long, tapered and curved so that no rotation maps it onto itself, whose last 40 %
// is folded by 90 degrees at a hinge (a flap that droops): as a whole it fits best in a pose
// turned away from the true one, which lays the 60 % that did not move onto the source. A far
// alignment finds that pose by its closest half (AlignmentOptions::deformed_keep_fraction).
MatX3 tapered_bar(const MatX3& box) {
    MatX3 out = box;
    for (Index i = 0; i < box.rows(); ++i) {
        const double u = box(i, 2) / 0.1;
        out(i, 0) = box(i, 0) * (1.0 + u) + 0.02 * u * u;
        out(i, 1) = box(i, 1) * (1.0 + 0.5 * u);
    }
    return out;
}

TEST(RigidAlignmentDeformed, AFoldedFlapTakesThePoseOfThePartThatDidNotMove) {
    const mesh::TetMesh m = mesh::make_beam({5, 5, 26}, Vec3(0.02, 0.03, 0.1));
    const mesh::SurfaceMesh box = mesh::extract_boundary(m.tets, m.num_nodes()).compact(m.rest_positions);
    mesh::SurfaceMesh source = box;
    source.positions = tapered_bar(box.positions);
    // The fold: points beyond z = 6 cm turn by 90 degrees about the hinge line (parallel to y
    // through the bar's axis there).
    MatX3 folded = source.positions;
    const double hinge = 0.06;
    const Vec3 pivot(0.02 * 0.36, 0.0, hinge);
    const Mat3 fold = Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitY()).toRotationMatrix();
    for (Index i = 0; i < folded.rows(); ++i)
        if (box.positions(i, 2) > hinge + 1e-9)
            folded.row(i) = (fold * (Vec3(folded.row(i).transpose()) - pivot) + pivot).transpose();
    for (const double angle : {0.0, 150.0}) {
        const RigidTransform motion = motion_of(folded, angle, Vec3(1, 2, 3));
        const MatX3 target = motion.apply(folded);
        const AlignmentResult r = align_rigidly(target, source);
        EXPECT_TRUE(r.far) << angle;
        EXPECT_TRUE(r.deformed) << angle;
        EXPECT_LE(r.deformed_trimmed_rms, 0.5 * r.least_squares_trimmed_rms) << angle;
        const PoseError e = pose_error(r.transform, motion.inverse(), source);
        EXPECT_LT(e.rotation_deg, kApproximateRotationDeg) << angle;
        EXPECT_LT(e.translation, kApproximateTranslation) << angle;
        // Least squares alone (the trimmed stage off) takes a pose turned far from the true one.
        AlignmentOptions least_squares;
        least_squares.deformed_keep_fraction = 1.0;
        const AlignmentResult ls = align_rigidly(target, source, least_squares);
        EXPECT_FALSE(ls.deformed);
        EXPECT_GT(pose_error(ls.transform, motion.inverse(), source).rotation_deg, 10.0) << angle;
        EXPECT_LT(ls.rms_distance, r.rms_distance) << "least squares fits all points better, in the wrong pose";
    }
}

// On the straight beam the sagged target has tied poses; the smallest rotation is taken, so a
// target given in the source's frame stays in it.
TEST(RigidAlignmentBeam, TiedPosesKeepTheSmallestRotation) {
    const mesh::SurfaceMesh source = beam_surface();
    const MatX3 target =
        sagged(source.positions, 0.003).rowwise() + Eigen::RowVector3d(0.002, 0.001, -0.003);
    const AlignmentResult r = align_rigidly(target, source);
    EXPECT_GT(r.tied_poses, 1);
    EXPECT_LT(r.angle_deg, kApproximateRotationDeg);
    EXPECT_LT(r.rms_distance, r.candidates.front().rms * (1.0 + kTiedFraction) + 1e-9 * r.size);
}

// The paper's scenarios (the beam under gravity, held at both ends; on a plane under a cube)
// fit within the warning threshold: a deformed target is not reported far.
TEST(RigidAlignmentBeam, PaperScenariosAreNotFar) {
    for (const simulation::SimulationScene& scene :
         {simulation::paper_scenario_one(), simulation::paper_scenario_two()}) {
        const simulation::SimulationResult truth = simulation::run_simulation(scene);
        ASSERT_TRUE(truth.solve.converged);
        const mesh::BoundarySurface boundary =
            mesh::extract_boundary(scene.mesh.tets, scene.mesh.num_nodes());
        const mesh::SurfaceMesh source = boundary.compact(scene.mesh.rest_positions);
        const RigidTransform motion = motion_of(source.positions, 120.0, Vec3(1, 1, 1));
        const AlignmentResult r =
            align_rigidly(motion.apply(boundary.compact(truth.solve.positions).positions), source);
        EXPECT_FALSE(r.far) << r.rms_distance / r.size;
        EXPECT_TRUE(r.converged);
        EXPECT_GT(r.rms_distance, 1e-5 * r.size);  // deformed: a residual is left
    }
}

// A sphere fits no pose of the beam: the result is reported far.
TEST(RigidAlignmentBeam, FarFromTheTargetIsReported) {
    const mesh::SurfaceMesh beam = beam_surface();
    const MatX3 sphere =
        test::icosphere(3, 0.012).positions.rowwise() + Eigen::RowVector3d(0.005, 0.005, 0.03);
    const AlignmentResult r = align_rigidly(sphere, beam);
    EXPECT_TRUE(r.far);
    EXPECT_GT(r.rms_distance, kAlignmentWarnRmsFraction * r.size);
    AlignmentOptions lenient;
    lenient.warn_rms_fraction = 1.0;
    EXPECT_FALSE(align_rigidly(sphere, beam, lenient).far);
}

// One closest-point pass is not convergence.
TEST(RigidAlignmentBeam, AtTheIterationCapIsNotConverged) {
    const mesh::SurfaceMesh beam = beam_surface();
    const MatX3 target =
        sagged(motion_of(beam.positions, 120.0, Vec3(1, 1, 1)).apply(beam.positions), 0.002);
    AlignmentOptions capped;
    capped.max_iterations = 1;
    const AlignmentResult r = align_rigidly(target, beam, capped);
    EXPECT_FALSE(r.converged);
    EXPECT_EQ(r.iterations, 1);
    EXPECT_TRUE(align_rigidly(target, beam).converged);
}

// The result records the transform as a matrix, a translation and an axis-angle, the starts and
// the candidates, best first.
TEST(RigidAlignmentBeam, RecordsTheTransform) {
    const mesh::SurfaceMesh beam = beam_surface();
    const RigidTransform motion = motion_of(beam.positions, 120.0, Vec3(1, -2, 0.5));
    const AlignmentResult r = align_rigidly(sagged(motion.apply(beam.positions), 0.001), beam);
    EXPECT_NEAR(r.transform.rotation.determinant(), 1.0, 1e-12);
    EXPECT_LT(
        (Eigen::AngleAxisd(r.angle_deg * std::numbers::pi / 180.0, r.axis).toRotationMatrix() -
         r.transform.rotation)
            .norm(),
        1e-12);
    EXPECT_EQ(r.starts, 3 * (24 + AlignmentOptions{}.uniform_starts));
    EXPECT_GE(r.start, 0);
    EXPECT_LT(r.start, r.starts);
    ASSERT_FALSE(r.candidates.empty());
    for (size_t k = 1; k < r.candidates.size(); ++k)
        EXPECT_LE(r.candidates[k - 1].rms, r.candidates[k].rms);
    EXPECT_NEAR(r.size, diagonal(beam.positions), 1e-15);
    EXPECT_LT(r.rms_distance, r.initial_rms_distance);
}

// Same bits with one thread as with all.
TEST(RigidAlignmentBeam, SameResultWhateverTheThreadCount) {
    const mesh::SurfaceMesh beam = beam_surface();
    const MatX3 target = seen_from(
        {motion_of(beam.positions, 150.0, Vec3(0, 1, 1)).apply(beam.positions), beam.faces},
        Vec3(1, 0.2, 0.1));
    const AlignmentResult all = align_rigidly(target, beam);
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    const AlignmentResult single = align_rigidly(target, beam);
    EXPECT_EQ(all.transform.rotation, single.transform.rotation);
    EXPECT_EQ(all.transform.translation, single.transform.translation);
    EXPECT_EQ(all.rms_distance, single.rms_distance);
    EXPECT_EQ(all.start, single.start);
}

TEST(RigidAlignmentBeam, RejectsBadInput) {
    const mesh::SurfaceMesh beam = beam_surface();
    EXPECT_THROW(align_rigidly(beam.positions.topRows(2), beam), Error);
    AlignmentOptions none;
    none.refined_poses = 0;
    EXPECT_THROW(align_rigidly(beam.positions, beam, none), Error);
    AlignmentOptions all;
    all.keep_fraction = 1.5;
    EXPECT_THROW(align_rigidly(beam.positions, beam, all), Error);
    MatX3 target = beam.positions;
    target(7, 1) = std::numeric_limits<double>::quiet_NaN();
    try {
        align_rigidly(target, beam);
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("target point 7"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace rigid_alignment_test
}  // namespace bcid::registration
