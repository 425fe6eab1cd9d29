// Tests of force_figure: a well-formed SVG of the expected size, one arrow per force and colour.
#include <bcid/metrics/force_figure.hpp>

#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/mesh/extract_boundary.hpp>

#include "figure_test_support.hpp"

#include <gtest/gtest.h>

namespace bcid::metrics {
namespace {

ForceFigureInput beam_input(Index truth_arrows, Index identified_arrows) {
    const mesh::TetMesh beam = mesh::make_beam({3, 3, 7}, Vec3(0.01, 0.01, 0.06));
    ForceFigureInput in;
    in.surface = mesh::extract_boundary(beam.tets, beam.num_nodes()).compact(beam.rest_positions);
    in.truth_points = beam.rest_positions.topRows(truth_arrows);
    // replicate, not col(1) of a matrix that may be empty (a null pointer offset: UB).
    in.truth_forces = Eigen::RowVector3d(0.0, 1e-3, 0.0).replicate(truth_arrows, 1);
    in.identified_points = beam.rest_positions.bottomRows(identified_arrows);
    in.identified_forces = Eigen::RowVector3d(0.0, 2e-3, 0.0).replicate(identified_arrows, 1);
    MatX3 support = MatX3::Zero(beam.num_nodes(), 3);
    support.col(1).setConstant(1e-3);
    in.view = choose_view(beam.rest_positions, support, 30.0, 25.0);
    in.title = "Boundary forces";
    in.subtitle = "truth & identified";
    return in;
}

TEST(FigureForces, IsAWellFormedSvgOfTheExpectedSize) {
    const ForceFigureInput in = beam_input(5, 7);
    const std::string svg = force_figure_svg(in);
    test::expect_svg_of_size(svg, kForceFigureWidth, kForceFigureHeight);
    EXPECT_EQ(test::count(svg, "<polygon"), in.surface.num_faces());
    EXPECT_NE(svg.find("truth &amp; identified"), std::string::npos);
    EXPECT_NE(svg.find(" mm<"), std::string::npos);       // length scale bar
    EXPECT_NE(svg.find(" N (arrow"), std::string::npos);  // force scale
}

TEST(FigureForces, OneArrowPerForceInItsColour) {
    const std::string svg = force_figure_svg(beam_input(5, 7));
    // Each arrow is a line and a head; the legend adds one arrow of each colour.
    EXPECT_EQ(test::count(svg, R"(stroke="#d62728")"), 5 + 1);
    EXPECT_EQ(test::count(svg, R"(stroke="#2ca02c")"), 7 + 1);
    EXPECT_NE(svg.find("truth (5 nodes)"), std::string::npos);
    EXPECT_NE(svg.find("identified (7 nodes)"), std::string::npos);
}

TEST(FigureForces, NoForcesStillDrawsTheSurface) {
    const std::string svg = force_figure_svg(beam_input(0, 0));
    test::expect_svg_of_size(svg, kForceFigureWidth, kForceFigureHeight);
    EXPECT_EQ(test::count(svg, R"(stroke="#d62728")"), 1);
}

}  // namespace
}  // namespace bcid::metrics
