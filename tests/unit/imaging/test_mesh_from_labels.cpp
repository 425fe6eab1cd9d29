#include <bcid/imaging/mesh_from_labels.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/extract_boundary.hpp>

#include "support/surface_meshes.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <utility>

namespace bcid::imaging {
namespace {

constexpr double kMm = 1e-3;
constexpr int kBall = 3;

/// A ball of label kBall (voxel centres within `radius` of the grid's centre) in an image of
/// `size` voxels; a slab of label 1 at the k = 0 face, 0 elsewhere.
Image3 ball_image(std::array<Index, 3> size, const Vec3& spacing, const Mat3& direction,
                  const Vec3& origin, double radius) {
    Image3 image;
    image.size = size;
    image.spacing = spacing;
    image.direction = direction;
    image.origin = origin;
    image.values.assign(static_cast<std::size_t>(image.num_voxels()), 0.0f);
    const GridTransform grid(image);
    const Vec3 centre = grid.world(0.5 * Vec3(size[0] - 1.0, size[1] - 1.0, size[2] - 1.0));
    for (Index k = 0; k < size[2]; ++k)
        for (Index j = 0; j < size[1]; ++j)
            for (Index i = 0; i < size[0]; ++i) {
                float& v = image.values[static_cast<std::size_t>(image.linear_index(i, j, k))];
                const Vec3 x = grid.world(Vec3(i, j, k));
                if ((x - centre).norm() <= radius)
                    v = kBall;
                else if (k < 2)
                    v = 1.0f;
            }
    return image;
}

/// The ball of radius 10 mm on a 32^3 grid of 1 mm voxels.
Image3 axis_aligned_ball() {
    return ball_image({32, 32, 32}, Vec3::Constant(kMm), Mat3::Identity(), Vec3::Zero(), 10 * kMm);
}

Vec3 grid_centre(const Image3& image) {
    return GridTransform(image).world(
        0.5 * Vec3(image.size[0] - 1.0, image.size[1] - 1.0, image.size[2] - 1.0));
}

double label_volume(const Image3& image, int label) {
    Index count = 0;
    for (float v : image.values) count += v == static_cast<float>(label) ? 1 : 0;
    return static_cast<double>(count) * image.voxel_volume();
}

double mesh_volume(const mesh::TetMesh& m) {
    double volume = 0.0;
    for (Index t = 0; t < m.num_tets(); ++t)
        volume += mesh::signed_volume(m.rest_positions, m.tets, t);
    return volume;
}

/// Volume-weighted centroid of the tets.
Vec3 centroid(const mesh::TetMesh& m) {
    Vec3 sum = Vec3::Zero();
    double volume = 0.0;
    for (Index t = 0; t < m.num_tets(); ++t) {
        const double v = mesh::signed_volume(m.rest_positions, m.tets, t);
        Vec3 c = Vec3::Zero();
        for (int k = 0; k < 4; ++k) c += m.rest_positions.row(m.tets(t, k)).transpose() / 4.0;
        sum += v * c;
        volume += v;
    }
    return sum / volume;
}

/// Every tet positively oriented, no unused or out-of-range node.
void expect_valid(const mesh::TetMesh& m) {
    ASSERT_GT(m.num_tets(), 0);
    EXPECT_NO_THROW(mesh::check_for_simulation(m, "mesh"));
    double smallest = 1.0;
    for (Index t = 0; t < m.num_tets(); ++t)
        smallest = std::min(smallest, mesh::signed_volume(m.rest_positions, m.tets, t));
    EXPECT_GT(smallest, 0.0);
}

/// The report's figures as test properties (in the XML output), with the expected volume.
void record(const MeshingReport& report, double expected_volume) {
    ::testing::Test::RecordProperty("expected_volume_mm3",
                                    std::to_string(expected_volume / (kMm * kMm * kMm)));
    ::testing::Test::RecordProperty("nodes", std::to_string(report.nodes));
    ::testing::Test::RecordProperty("tets", std::to_string(report.tets));
    ::testing::Test::RecordProperty("attempts", std::to_string(report.attempts));
    ::testing::Test::RecordProperty("cell_size_mm", std::to_string(report.cell_size / kMm));
    ::testing::Test::RecordProperty("min_dihedral_deg", std::to_string(report.min_dihedral_deg));
    ::testing::Test::RecordProperty("volume_mm3",
                                    std::to_string(report.volume / (kMm * kMm * kMm)));
}

/// Runs `call` and expects a bcid::Error whose message contains every one of `parts`.
void expect_error(const std::function<void()>& call, std::initializer_list<std::string> parts) {
    try {
        call();
        ADD_FAILURE() << "no bcid::Error thrown";
    } catch (const Error& e) {
        const std::string message = e.what();
        for (const std::string& part : parts)
            EXPECT_NE(message.find(part), std::string::npos) << message << "\nlacks: " << part;
    }
}

// The surface vertices lie on the label's boundary and the facets are chords of it, within
// facet_distance: on a convex region the mesh is smaller than the label. The default distance
// (half a voxel) loses about 3 % on this ball of radius 10 voxels (1 % at 20 voxels); a quarter
// voxel keeps it within 2 %.
constexpr double kDefaultVolumeTolerance = 0.035;

TEST(MeshFromLabels, BallIsValidAndKeepsTheLabelVolume) {
    const Image3 image = axis_aligned_ball();
    MeshingOptions options;
    options.facet_distance = 0.25 * kMm;
    MeshingReport report;
    const mesh::TetMesh m = mesh_from_labels(image, kBall, options, "ball", &report);
    record(report, label_volume(image, kBall));
    expect_valid(m);
    const double expected = label_volume(image, kBall);
    EXPECT_NEAR(mesh_volume(m) / expected, 1.0, 0.02);
    EXPECT_NEAR(report.volume, mesh_volume(m), 1e-12 * expected);
    EXPECT_EQ(report.nodes, m.num_nodes());
    EXPECT_EQ(report.tets, m.num_tets());
    EXPECT_EQ(report.attempts, 1);
    EXPECT_DOUBLE_EQ(report.cell_size, 3 * kMm);  // the default: 3 voxels
    EXPECT_GT(report.min_dihedral_deg, 0.0);
    EXPECT_LT(report.min_dihedral_deg, 70.6);  // no tet beats the regular one
    // Only the ball (label 3), not the slab of label 1: the mesh stays within the ball's box.
    const Vec3 centre = grid_centre(image);
    for (Index v = 0; v < m.num_nodes(); ++v)
        EXPECT_LT((m.rest_positions.row(v).transpose() - centre).norm(), 11 * kMm);

    const mesh::TetMesh coarse = mesh_from_labels(image, kBall, {}, "ball");
    expect_valid(coarse);
    EXPECT_LT(mesh_volume(coarse), expected);
    EXPECT_NEAR(mesh_volume(coarse) / expected, 1.0, kDefaultVolumeTolerance);
}

TEST(MeshFromLabels, ObliqueImageGivesWorldCoordinates) {
    const Mat3 rotation =
        Eigen::AngleAxisd(30.0 * M_PI / 180.0, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    const Vec3 spacing(0.8 * kMm, 1.0 * kMm, 1.2 * kMm);
    const Vec3 origin(0.12, -0.04, 0.31);
    const double radius = 9 * kMm;
    const Image3 image = ball_image({28, 24, 20}, spacing, rotation, origin, radius);
    MeshingReport report;
    const mesh::TetMesh m = mesh_from_labels(image, kBall, {}, "oblique", &report);
    record(report, label_volume(image, kBall));
    expect_valid(m);
    const Vec3 centre = grid_centre(image);
    const double voxel = spacing.maxCoeff();
    EXPECT_LT((centroid(m) - centre).norm(), voxel);
    EXPECT_NEAR(mesh_volume(m) / label_volume(image, kBall), 1.0, kDefaultVolumeTolerance);
    const mesh::BoundarySurface boundary = mesh::extract_boundary(m.tets, m.num_nodes());
    ASSERT_GT(boundary.nodes.size(), 0);
    double worst = 0.0;
    for (int v : boundary.nodes)
        worst = std::max(worst,
                         std::abs((m.rest_positions.row(v).transpose() - centre).norm() - radius));
    EXPECT_LT(worst, voxel);
    ::testing::Test::RecordProperty("centroid_error_mm",
                                    std::to_string((centroid(m) - centre).norm() / kMm));
    ::testing::Test::RecordProperty("worst_boundary_mm", std::to_string(worst / kMm));
}

TEST(MeshFromLabels, ReflectingDirectionStillGivesPositiveTets) {
    Mat3 reflection = Eigen::AngleAxisd(0.4, Vec3::UnitZ()).toRotationMatrix();
    reflection.col(0) *= -1.0;
    ASSERT_LT(reflection.determinant(), 0.0);
    const Image3 image = ball_image({32, 32, 32}, Vec3::Constant(kMm), reflection,
                                    Vec3(0.01, 0.02, -0.03), 10 * kMm);
    MeshingReport report;
    const mesh::TetMesh m = mesh_from_labels(image, kBall, {}, "reflected", &report);
    record(report, label_volume(image, kBall));
    expect_valid(m);
    EXPECT_NEAR(mesh_volume(m) / label_volume(image, kBall), 1.0, kDefaultVolumeTolerance);
    EXPECT_LT((centroid(m) - grid_centre(image)).norm(), kMm);
}

TEST(MeshFromLabels, TargetElementCountIsMetWithinTenPercent) {
    MeshingOptions options;
    options.target_elements = 3000;
    MeshingReport report;
    const Image3 image = axis_aligned_ball();
    const mesh::TetMesh m = mesh_from_labels(image, kBall, options, "target", &report);
    record(report, label_volume(image, kBall));
    expect_valid(m);
    EXPECT_NEAR(static_cast<double>(m.num_tets()), 3000.0, 300.0)
        << "after " << report.attempts << " attempts, cell size " << report.cell_size / kMm
        << " mm";
    EXPECT_GE(report.attempts, 1);
    EXPECT_LE(report.attempts, 4);
}

TEST(MeshFromLabels, SameInputGivesTheSameMesh) {
    const Image3 image = axis_aligned_ball();
    const mesh::TetMesh a = mesh_from_labels(image, kBall, {}, "first");
    const mesh::TetMesh b = mesh_from_labels(image, kBall, {}, "second");
    ASSERT_EQ(a.num_nodes(), b.num_nodes());
    ASSERT_EQ(a.num_tets(), b.num_tets());
    EXPECT_TRUE(a.rest_positions == b.rest_positions);
    EXPECT_TRUE(a.tets == b.tets);
}

TEST(MeshFromLabels, WithoutOptimisationStillValid) {
    MeshingOptions options;
    options.optimise = false;
    MeshingReport report;
    const Image3 image = axis_aligned_ball();
    const mesh::TetMesh m = mesh_from_labels(image, kBall, options, "raw", &report);
    record(report, label_volume(image, kBall));
    expect_valid(m);
    EXPECT_NEAR(mesh_volume(m) / label_volume(image, kBall), 1.0, kDefaultVolumeTolerance);
}

TEST(MeshFromLabels, LabelTouchingTheBorderGivesAClosedMesh) {
    // Label 2 fills the whole 6^3 image: the padding closes its surface.
    Image3 image;
    image.size = {6, 6, 6};
    image.spacing = Vec3::Constant(kMm);
    image.values.assign(216, 2.0f);
    const mesh::TetMesh m = mesh_from_labels(image, 2, {}, "cube");
    expect_valid(m);
    EXPECT_NO_THROW(mesh::extract_closed_boundary(m.rest_positions, m.tets, "cube"));
    // The surface is the trilinear 0.5 level of the padded mask: half a voxel beyond the
    // outer voxel centres on the faces, rounded at the edges and corners, which the 3-voxel
    // facets cut further: the volume is somewhat below the 6^3 voxels.
    const double ratio = mesh_volume(m) / (216 * kMm * kMm * kMm);
    EXPECT_GT(ratio, 0.8);
    EXPECT_LT(ratio, 1.0);
}

TEST(MeshFromLabels, SmallSeparateComponentIsMeshed) {
    // The ball and a 3^3 cube of the same label in a corner, far from it: CGAL's default seeding
    // (random rays from the image centre) misses the cube; bcid seeds every component.
    Image3 image = axis_aligned_ball();
    for (Index k = 27; k < 30; ++k)
        for (Index j = 1; j < 4; ++j)
            for (Index i = 1; i < 4; ++i)
                image.values[static_cast<std::size_t>(image.linear_index(i, j, k))] = kBall;
    const mesh::TetMesh m = mesh_from_labels(image, kBall, {}, "two parts");
    expect_valid(m);
    const Vec3 cube_centre = Vec3(2, 2, 28) * kMm;
    double cube_volume = 0.0;
    for (Index t = 0; t < m.num_tets(); ++t)
        if ((m.rest_positions.row(m.tets(t, 0)).transpose() - cube_centre).norm() < 3 * kMm)
            cube_volume += mesh::signed_volume(m.rest_positions, m.tets, t);
    // 27 voxels; the rounded edges and corners of so small a cube lose a good part.
    EXPECT_GT(cube_volume, 0.5 * 27 * kMm * kMm * kMm);
    EXPECT_LT(cube_volume, 1.0 * 27 * kMm * kMm * kMm);
}

TEST(MeshFromLabels, AbsentLabelNamesTheLabelsPresent) {
    const Image3 image = axis_aligned_ball();
    expect_error([&] { mesh_from_labels(image, 7, {}, "segmentation.nii.gz"); },
                 {"segmentation.nii.gz", "label 7 is absent", "labels present: 1, 3)"});  // 0 is the background
    expect_error([&] { mesh_from_labels(image, 0, {}, "segmentation.nii.gz"); },
                 {"segmentation.nii.gz", "label 0 is the background"});
}

TEST(MeshFromLabels, BadOptionsAreRefused) {
    Image3 image;
    image.size = {4, 4, 4};
    image.spacing = Vec3::Constant(kMm);
    image.values.assign(64, 1.0f);
    const auto with = [&](const std::function<void(MeshingOptions&)>& change) {
        MeshingOptions options;
        change(options);
        return [&image, options] { mesh_from_labels(image, 1, options, "opts"); };
    };
    expect_error(with([](MeshingOptions& o) { o.cell_size = -1e-3; }), {"opts", "cell_size"});
    expect_error(with([](MeshingOptions& o) { o.facet_size = NAN; }), {"opts", "facet_size"});
    expect_error(with([](MeshingOptions& o) { o.facet_distance = INFINITY; }),
                 {"opts", "facet_distance"});
    expect_error(with([](MeshingOptions& o) { o.facet_angle_deg = 35; }),
                 {"opts", "facet_angle_deg", "(0, 30]"});
    expect_error(with([](MeshingOptions& o) { o.facet_angle_deg = 0; }),
                 {"opts", "facet_angle_deg"});
    expect_error(with([](MeshingOptions& o) { o.radius_edge_ratio = 1.5; }),
                 {"opts", "radius_edge_ratio", "below 2"});
    expect_error(with([](MeshingOptions& o) { o.target_elements = -5; }),
                 {"opts", "target_elements", "negative"});
}

TEST(MeshFromLabels, EmptyOrInvalidImageIsRefused) {
    expect_error([] { mesh_from_labels(Image3{}, 1, {}, "empty.nrrd"); }, {"empty.nrrd", "empty"});
    Image3 image;
    image.size = {2, 2, 2};
    image.values.assign(8, 1.0f);
    image.spacing = Vec3(kMm, 0.0, kMm);
    expect_error([&] { mesh_from_labels(image, 1, {}, "flat.nrrd"); }, {"flat.nrrd", "spacing"});
}

// ---- mesh_from_surface ------------------------------------------------------------------

/// An icosphere (tests/support) of `radius` about `centre`.
mesh::SurfaceMesh icosphere(const Vec3& centre, double radius, int levels) {
    mesh::SurfaceMesh s = bcid::test::icosphere(levels, radius);
    s.positions.rowwise() += centre.transpose();
    return s;
}

TEST(MeshFromSurface, IcosphereIsValidAndKeepsItsVolume) {
    const Vec3 centre(0.05, -0.02, 0.1);
    const mesh::SurfaceMesh surface = icosphere(centre, 10 * kMm, 3);
    const double enclosed = mesh::enclosed_volume(surface);
    ASSERT_GT(enclosed, 0.0);
    MeshingReport report;
    const mesh::TetMesh m = mesh_from_surface(surface, {}, "sphere.stl", &report);
    record(report, enclosed);
    expect_valid(m);
    EXPECT_NEAR(mesh_volume(m) / enclosed, 1.0, 0.03);
    EXPECT_LT((centroid(m) - centre).norm(), 0.2 * kMm);
    // The default cell size: a twentieth of the bounding box diagonal.
    const Vec3 extent =
        surface.positions.colwise().maxCoeff() - surface.positions.colwise().minCoeff();
    EXPECT_NEAR(report.cell_size, extent.norm() / 20.0, 1e-12);
    EXPECT_EQ(report.attempts, 1);
}

// Two separate closed surfaces, a 10 mm ball and a 5 mm one 30 mm beside it: CGAL's default
// seeding (rays from the bounding box's centre) left the small ball out of the mesh without a
// word; bcid seeds every component.
TEST(MeshFromSurface, EveryClosedComponentIsMeshed) {
    mesh::SurfaceMesh large = icosphere(Vec3::Zero(), 10 * kMm, 4);
    const mesh::SurfaceMesh small = icosphere(Vec3(30 * kMm, 0, 0), 5 * kMm, 4);
    mesh::SurfaceMesh both;
    both.positions.resize(large.positions.rows() + small.positions.rows(), 3);
    both.positions << large.positions, small.positions;
    both.faces.resize(large.num_faces() + small.num_faces(), 3);
    both.faces << large.faces, (small.faces.array() + static_cast<int>(large.positions.rows())).matrix();
    MeshingOptions options;
    options.cell_size = 1.5 * kMm;
    const mesh::TetMesh m = mesh_from_surface(both, options, "two.stl");
    expect_valid(m);
    double in_small = 0.0;
    for (Index t = 0; t < m.num_tets(); ++t)
        if (m.rest_positions(m.tets(t, 0), 0) > 20 * kMm) in_small += mesh::signed_volume(m.rest_positions, m.tets, t);
    EXPECT_NEAR(in_small / mesh::enclosed_volume(small), 1.0, 0.05);
    EXPECT_NEAR(mesh_volume(m) / mesh::enclosed_volume(both), 1.0, 0.05);
}

TEST(MeshFromSurface, OpenSurfaceIsRefused) {
    mesh::SurfaceMesh surface = icosphere(Vec3::Zero(), 10 * kMm, 1);
    mesh::SurfaceMesh open;
    open.positions = surface.positions;
    open.faces = surface.faces.topRows(surface.num_faces() - 1);
    expect_error([&] { mesh_from_surface(open, {}, "open.stl"); },
                 {"open.stl", "not closed", "3 boundary edges"});
}

TEST(MeshFromSurface, BadOptionsAreRefused) {
    MeshingOptions options;
    options.radius_edge_ratio = 1.0;
    expect_error([&] { mesh_from_surface(icosphere(Vec3::Zero(), kMm, 1), options, "s.stl"); },
                 {"s.stl", "radius_edge_ratio"});
}

}  // namespace
}  // namespace bcid::imaging
