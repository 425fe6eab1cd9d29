// Tests of stress_figure: the image size, a coloured surface, the colour bar ends, bad input.
#include <bcid/metrics/stress_figure.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/metrics/colour_map.hpp>

#include <gtest/gtest.h>

#include <cstdlib>
#include <set>

namespace bcid::metrics {
namespace {

StressFigureInput beam_input() {
    const mesh::TetMesh beam = mesh::make_beam({3, 3, 7}, Vec3(0.01, 0.01, 0.06));
    StressFigureInput in;
    in.surface = mesh::extract_boundary(beam.tets, beam.num_nodes()).compact(beam.rest_positions);
    in.stress = 1000.0 * in.surface.positions.col(2) / 0.06;  // 0 to 1000 Pa along the beam
    const MatX3 up = MatX3::Constant(1, 3, 0.0) + Eigen::RowVector3d(0, 1, 0);
    in.panels = {{choose_view(in.surface.positions, up, 30.0, 25.0), "seen from above"},
                 {choose_view(in.surface.positions, up, 30.0, -25.0), "seen from below"}};
    in.title = "von Mises stress";
    in.subtitle = "test";
    return in;
}

bool close(Rgb a, Rgb b, int tolerance) {
    return std::abs(a.r - b.r) <= tolerance && std::abs(a.g - b.g) <= tolerance &&
           std::abs(a.b - b.b) <= tolerance;
}

TEST(FigureStress, HasTheExpectedSizeAndShowsTheColourMap) {
    const RgbImage image = stress_figure(beam_input());
    EXPECT_EQ(image.width, kStressFigureWidth);
    EXPECT_EQ(image.height, kStressFigureHeight);
    std::set<int> colours;
    Index white = 0;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            const Rgb c = image.at(x, y);
            colours.insert(c.r << 16 | c.g << 8 | c.b);
            white += c.r == 255 && c.g == 255 && c.b == 255;
        }
    EXPECT_GT(colours.size(), 200u);  // a gradient, not a blank page
    EXPECT_GT(white, image.width * image.height / 4);
    EXPECT_LT(white, image.width * image.height);
    // Colour bar (x 1010..1042, y 140..790): the top is the maximum, the bottom zero.
    EXPECT_TRUE(close(image.at(1026, 143), viridis(1.0), 6));
    EXPECT_TRUE(close(image.at(1026, 786), viridis(0.0), 6));
}

TEST(FigureStress, BadStressThrows) {
    StressFigureInput in = beam_input();
    in.stress.conservativeResize(in.stress.size() - 1);
    EXPECT_THROW(stress_figure(in), Error);
    in = beam_input();
    in.stress[3] = -1.0;
    EXPECT_THROW(stress_figure(in), Error);
    in = beam_input();
    in.panels.clear();
    EXPECT_THROW(stress_figure(in), Error);
}

}  // namespace
}  // namespace bcid::metrics
