// Software rasterisation of the stress figure.
#include <bcid/metrics/stress_figure.hpp>

#include <bcid/core/error.hpp>
#include <bcid/metrics/axis_ticks.hpp>
#include <bcid/metrics/colour_map.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace bcid::metrics {

namespace {

constexpr int kSuper = 2;  // supersampling factor (anti-aliasing by the box filter)
constexpr Rgb kBlack{0, 0, 0};
constexpr Rgb kDark{60, 60, 60};

Rgb scaled(Rgb c, double f) {
    const auto s = [f](std::uint8_t v) {
        return static_cast<std::uint8_t>(std::clamp(std::lround(v * f), 0L, 255L));
    };
    return {s(c.r), s(c.g), s(c.b)};
}

// Renders the surface with view `view` into the pixel rectangle, stress mapped over [lo, hi].
void render_panel(RgbImage& image, std::vector<float>& depth, const mesh::SurfaceMesh& surface,
                  const VecX& stress, const View& view, double lo, double hi, int left, int top,
                  int width, int height) {
    MatX3 v(surface.num_vertices(), 3);
    for (Index i = 0; i < surface.num_vertices(); ++i)
        v.row(i) = to_view(view, surface.positions.row(i));
    const ScreenFit fit =
        fit_to_rectangle(v.colwise().minCoeff(), v.colwise().maxCoeff(), left, top, width, height);
    const double edge_px = 0.9 * kSuper;  // darkened band along triangle edges (the mesh shows)
    for (Index f = 0; f < surface.num_faces(); ++f) {
        Vec2 p[3];
        double z[3], s[3];
        for (int k = 0; k < 3; ++k) {
            const Index i = surface.faces(f, k);
            p[k] = fit.pixel(v.row(i));
            z[k] = v(i, 2);
            s[k] = stress[i];
        }
        const double area =
            (p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[1] - p[0]).y() * (p[2] - p[0]).x();
        if (std::abs(area) < 1e-12) continue;
        const Vec3 n = (Vec3(surface.positions.row(surface.faces(f, 1))) -
                        Vec3(surface.positions.row(surface.faces(f, 0))))
                           .cross(Vec3(surface.positions.row(surface.faces(f, 2))) -
                                  Vec3(surface.positions.row(surface.faces(f, 0))))
                           .normalized();
        const double shade = 0.72 + 0.28 * std::abs(n.dot(view.toward));
        const int x0 =
            std::max(left, static_cast<int>(std::floor(std::min({p[0].x(), p[1].x(), p[2].x()}))));
        const int x1 =
            std::min(left + width - 1,
                     static_cast<int>(std::ceil(std::max({p[0].x(), p[1].x(), p[2].x()}))));
        const int y0 =
            std::max(top, static_cast<int>(std::floor(std::min({p[0].y(), p[1].y(), p[2].y()}))));
        const int y1 =
            std::min(top + height - 1,
                     static_cast<int>(std::ceil(std::max({p[0].y(), p[1].y(), p[2].y()}))));
        double edge_len[3];
        for (int k = 0; k < 3; ++k) edge_len[k] = (p[(k + 2) % 3] - p[(k + 1) % 3]).norm();
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                const Vec2 q(x + 0.5, y + 0.5);
                double w[3];
                for (int k = 0; k < 3; ++k) {
                    const Vec2 a = p[(k + 1) % 3], b = p[(k + 2) % 3];
                    w[k] = ((b - a).x() * (q - a).y() - (b - a).y() * (q - a).x()) / area;
                }
                if (w[0] < 0 || w[1] < 0 || w[2] < 0) continue;
                const double zq = w[0] * z[0] + w[1] * z[1] + w[2] * z[2];
                float& zb = depth[static_cast<size_t>(y) * static_cast<size_t>(image.width) + x];
                if (zq <= zb) continue;
                zb = static_cast<float>(zq);
                const double sq = w[0] * s[0] + w[1] * s[1] + w[2] * s[2];
                double edge = std::numeric_limits<double>::max();  // distance to the nearest edge
                for (int k = 0; k < 3; ++k)
                    edge = std::min(edge, w[k] * std::abs(area) / edge_len[k]);
                const double light = shade * (edge < edge_px ? 0.86 : 1.0);
                image.set(x, y, scaled(viridis((sq - lo) / (hi - lo)), light));
            }
    }
    // World axes in the margin left of the panel.
    const Vec2 o(left - 60.0 * kSuper, top + 0.5 * height);
    for (int k = 0; k < 3; ++k) {
        const Vec3 a = to_view(view, Vec3::Unit(k));
        const Vec2 e = o + 36.0 * kSuper * Vec2(a.x(), -a.y());
        draw_line(image, o.x(), o.y(), e.x(), e.y(), 2.0 * kSuper, kDark);
        draw_text(image, static_cast<int>(e.x() + 9 * kSuper * a.x()) - 5 * kSuper,
                  static_cast<int>(e.y() - 9 * kSuper * a.y()) - 7 * kSuper,
                  std::string(1, "xyz"[k]), 2 * kSuper, kDark);
    }
}

}  // namespace

RgbImage stress_figure(const StressFigureInput& in) {
    if (in.stress.size() != in.surface.num_vertices())
        fail("stress figure: {} stress values for {} surface vertices", in.stress.size(),
             in.surface.num_vertices());
    if (in.panels.empty()) fail("stress figure: no view to draw");
    for (Index i = 0; i < in.stress.size(); ++i)
        if (!std::isfinite(in.stress[i]) || in.stress[i] < 0.0)
            fail("stress figure: the stress of vertex {} is {} Pa", i, in.stress[i]);
    const int W = kStressFigureWidth * kSuper, H = kStressFigureHeight * kSuper;
    RgbImage image(W, H);
    std::vector<float> depth(static_cast<size_t>(W) * H, -std::numeric_limits<float>::infinity());
    // Colours span [0, max] exactly; the ticks are the round values inside.
    const double lo = 0.0, hi = std::max(in.stress.maxCoeff(), 1e-12);
    std::vector<double> ticks = nice_ticks(lo, hi, 6);
    const double step = ticks[1] - ticks[0];
    std::erase_if(ticks, [&](double t) { return t > hi * (1.0 + 1e-9); });

    const int S = kSuper;
    draw_text(image, (W - text_width(in.title, 3 * S)) / 2, 14 * S, in.title, 3 * S, kBlack);
    draw_text(image, (W - text_width(in.subtitle, 2 * S)) / 2, 52 * S, in.subtitle, 2 * S, kDark);
    const int panels = static_cast<int>(in.panels.size());
    const int ptop = 84, pheight = (kStressFigureHeight - ptop - 10) / panels;
    for (int k = 0; k < panels; ++k) {
        const int top = (ptop + k * pheight) * S;
        render_panel(image, depth, in.surface, in.stress, in.panels[static_cast<size_t>(k)].view,
                     lo, hi, 110 * S, top + 24 * S, 870 * S, (pheight - 30) * S);
        draw_text(image, 24 * S, top + 4 * S, in.panels[static_cast<size_t>(k)].caption, 2 * S,
                  kDark);
    }

    // Colour bar with ticks in Pa.
    const int bx = 1010 * S, bw = 32 * S, by0 = 140 * S, by1 = 790 * S;
    for (int y = by0; y < by1; ++y)
        fill_rect(image, bx, y, bw, 1,
                  viridis(1.0 - static_cast<double>(y - by0) / (by1 - by0 - 1)));
    for (const int y : {by0, by1}) draw_line(image, bx, y, bx + bw, y, S, kBlack);
    for (const int x : {bx, bx + bw}) draw_line(image, x, by0, x, by1, S, kBlack);
    for (const double t : ticks) {
        const double y = by1 - (t - lo) / (hi - lo) * (by1 - by0);
        draw_line(image, bx + bw, y, bx + bw + 8 * S, y, 1.5 * S, kBlack);
        draw_text(image, bx + bw + 12 * S, static_cast<int>(y) - 7 * S, format_tick(t, step), 2 * S,
                  kBlack);
    }
    const std::string label = "von Mises stress (Pa)";
    draw_text_vertical(image, 1150 * S, (by0 + by1) / 2 - text_width(label, 2 * S) / 2, label,
                       2 * S, kBlack);
    return downsample(image, kSuper);
}

}  // namespace bcid::metrics
