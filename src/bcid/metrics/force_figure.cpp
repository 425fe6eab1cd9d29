// Projected force view drawn as SVG markup.
#include <bcid/metrics/force_figure.hpp>

#include <bcid/metrics/axis_ticks.hpp>
#include <bcid/metrics/svg_document.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace bcid::metrics {

namespace {

constexpr const char* kTruthColour = "#d62728";
constexpr const char* kIdentifiedColour = "#2ca02c";
constexpr double kArrowFraction = 0.18;  // longest arrow / largest extent of the surface view

// Largest "nice" value (1, 2 or 5 times a power of ten) not above x > 0.
double nice_below(double x) {
    const double p = std::pow(10.0, std::floor(std::log10(x)));
    for (const double m : {5.0, 2.0, 1.0})
        if (m * p <= x) return m * p;
    return p;
}

// Arrow from a to b (pixels) with a filled head.
std::string arrow(const Vec2& a, const Vec2& b, const char* colour, double width) {
    const Vec2 d = b - a;
    const double len = d.norm();
    if (len < 1e-9) return "";
    const Vec2 u = d / len, n(-u.y(), u.x());
    const double head = std::min(10.0, 0.6 * len), half = 0.45 * head;
    const Vec2 base = b - head * u, l = base + half * n, r = base - half * n;
    return fmt::format(
        R"(<line x1="{:.2f}" y1="{:.2f}" x2="{:.2f}" y2="{:.2f}" stroke="{}" stroke-width="{}" stroke-opacity="0.85"/>)"
        "\n"
        R"(<path d="M {:.2f} {:.2f} L {:.2f} {:.2f} L {:.2f} {:.2f} z" fill="{}" fill-opacity="0.9"/>)",
        a.x(), a.y(), base.x(), base.y(), colour, width, b.x(), b.y(), l.x(), l.y(), r.x(), r.y(),
        colour);
}

}  // namespace

std::string force_figure_svg(const ForceFigureInput& in) {
    const View& view = in.view;
    const mesh::SurfaceMesh& s = in.surface;
    MatX3 v(s.num_vertices(), 3);
    for (Index i = 0; i < s.num_vertices(); ++i) v.row(i) = to_view(view, s.positions.row(i));
    Vec3 lo = v.colwise().minCoeff(), hi = v.colwise().maxCoeff();
    const double extent = std::max((hi - lo).head<2>().maxCoeff(), 1e-12);
    const double fmax = std::max(
        {in.truth_forces.rows() ? in.truth_forces.rowwise().norm().maxCoeff() : 0.0,
         in.identified_forces.rows() ? in.identified_forces.rowwise().norm().maxCoeff() : 0.0,
         1e-300});
    const double metres_per_newton = kArrowFraction * extent / fmax;
    for (const auto* pf : {&in.truth_points, &in.identified_points}) {  // arrows fit too
        const MatX3& f = pf == &in.truth_points ? in.truth_forces : in.identified_forces;
        for (Index i = 0; i < pf->rows(); ++i) {
            const Vec3 tip = to_view(view, Vec3(pf->row(i)) + metres_per_newton * Vec3(f.row(i)));
            lo = lo.cwiseMin(tip);
            hi = hi.cwiseMax(tip);
        }
    }
    const double top = 120, bottom = kForceFigureHeight - 70;
    const ScreenFit fit = fit_to_rectangle(lo, hi, 40, top, kForceFigureWidth - 80, bottom - top);

    SvgDocument svg(kForceFigureWidth, kForceFigureHeight);
    svg.text(kForceFigureWidth / 2.0, 32, in.title, 20, "middle", R"(font-weight="bold")");
    svg.text(kForceFigureWidth / 2.0, 56, in.subtitle, 13, "middle");

    // Surface: far triangles first, shaded by how squarely they face the viewer.
    std::vector<Index> order(static_cast<size_t>(s.num_faces()));
    std::iota(order.begin(), order.end(), Index{0});
    const auto depth = [&](Index f) {
        return v(s.faces(f, 0), 2) + v(s.faces(f, 1), 2) + v(s.faces(f, 2), 2);
    };
    std::sort(order.begin(), order.end(), [&](Index a, Index b) { return depth(a) < depth(b); });
    for (const Index f : order) {
        const Vec3 p0 = s.positions.row(s.faces(f, 0)), p1 = s.positions.row(s.faces(f, 1)),
                   p2 = s.positions.row(s.faces(f, 2));
        const Vec3 n = (p1 - p0).cross(p2 - p0).normalized();
        const int grey = static_cast<int>(150 + 90 * std::abs(n.dot(view.toward)));
        std::string points;
        for (int k = 0; k < 3; ++k) {
            const Vec2 q = fit.pixel(v.row(s.faces(f, k)));
            points += fmt::format("{:.2f},{:.2f} ", q.x(), q.y());
        }
        svg.add(fmt::format(
            R"~(<polygon points="{}" fill="rgb({},{},{})" fill-opacity="0.55" stroke="#7f7f7f" stroke-width="0.3" stroke-opacity="0.6"/>)~",
            points, grey, grey, grey));
    }
    // Forces: truth wide and underneath, identified narrow on top, so both show where they agree.
    const auto draw = [&](const MatX3& points, const MatX3& forces, const char* colour, double w) {
        for (Index i = 0; i < points.rows(); ++i) {
            const Vec3 p = points.row(i);
            const Vec3 tip = p + metres_per_newton * Vec3(forces.row(i));
            svg.add(arrow(fit.pixel(to_view(view, p)), fit.pixel(to_view(view, tip)), colour, w));
        }
    };
    draw(in.truth_points, in.truth_forces, kTruthColour, 3.0);
    draw(in.identified_points, in.identified_forces, kIdentifiedColour, 1.6);

    // Legend with the force scale.
    const double lx = 40, ly = 84;
    const double scale_force = nice_below(fmax);
    const double scale_px = scale_force * metres_per_newton * fit.scale;
    svg.add(arrow({lx, ly}, {lx + 36, ly}, kTruthColour, 3.0));
    svg.text(lx + 44, ly + 5, fmt::format("truth ({} nodes)", in.truth_points.rows()), 14);
    svg.add(arrow({lx + 230, ly}, {lx + 266, ly}, kIdentifiedColour, 1.6));
    svg.text(lx + 274, ly + 5, fmt::format("identified ({} nodes)", in.identified_points.rows()),
             14);
    svg.add(arrow({lx + 500, ly}, {lx + 500 + scale_px, ly}, "#404040", 2.0));
    svg.text(lx + 510 + scale_px, ly + 5,
             fmt::format("= {} N (arrow length scale)", format_tick(scale_force, scale_force)), 14);
    // World axes and a length scale bar, bottom left and right.
    const Vec2 origin(70, kForceFigureHeight - 40);
    for (int k = 0; k < 3; ++k) {
        const Vec3 axis = to_view(view, Vec3::Unit(k));
        const Vec2 end = origin + 36.0 * Vec2(axis.x(), -axis.y());
        svg.line(origin.x(), origin.y(), end.x(), end.y(), R"(stroke="black" stroke-width="1.5")");
        svg.text(end.x() + 4 * axis.x(), end.y() - 4 * axis.y() + 4, std::string(1, "xyz"[k]), 13,
                 "middle");
    }
    const double bar_m = nice_below(0.25 * extent);
    const double bar_px = bar_m * fit.scale;
    const double bx = kForceFigureWidth - 60 - bar_px, by = kForceFigureHeight - 35;
    svg.line(bx, by, bx + bar_px, by, R"(stroke="black" stroke-width="2")");
    for (const double x : {bx, bx + bar_px})
        svg.line(x, by - 5, x, by + 5, R"(stroke="black" stroke-width="2")");
    svg.text(bx + 0.5 * bar_px, by - 10,
             fmt::format("{} mm", format_tick(1000 * bar_m, 1000 * bar_m)), 13, "middle");
    return svg.str();
}

}  // namespace bcid::metrics
