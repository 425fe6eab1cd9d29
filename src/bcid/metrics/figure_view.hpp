// The orthographic camera of the figures: which way the surface is seen, and the fit of the
// projected scene into a pixel rectangle.
#pragma once

#include <bcid/core/types.hpp>

namespace bcid::metrics {

/// Orthographic view: unit screen axes in world coordinates (right-handed: toward = right x up).
struct View {
    Vec3 right = Vec3::UnitX();   ///< screen x, to the right
    Vec3 up = Vec3::UnitY();      ///< screen y, up
    Vec3 toward = Vec3::UnitZ();  ///< from the scene toward the viewer (larger = nearer)
};

/// A view with the longest principal axis of positions (#V x 3, m) to the right and, up, the
/// direction across it along which the forces (#V x 3, N) act most (sum of (F . u)^2), signed so
/// that their resultant points up; then turned by `azimuth_deg` about up and raised by
/// `elevation_deg` (negative: seen from below) so that the depth shows.
View choose_view(const MatX3& positions, const MatX3& forces, double azimuth_deg = 30.0,
                 double elevation_deg = 25.0);

/// View coordinates (right . x, up . x, toward . x) of a world point x (m).
Vec3 to_view(const View& view, const Vec3& x);

/// Affine map from view coordinates (m) to pixels (x right, y down), equal scale on both axes.
struct ScreenFit {
    double scale = 1.0;  ///< pixels per metre
    double x0 = 0.0;     ///< pixel x of view x = 0
    double y0 = 0.0;     ///< pixel y of view y = 0

    /// Pixel (x, y) of view coordinates v (m); the depth v.z is dropped.
    [[nodiscard]] Vec2 pixel(const Vec3& v) const {
        return {x0 + scale * v.x(), y0 - scale * v.y()};
    }
};

/// The largest ScreenFit that puts the view box [lo, hi] (m, x and y used) centred in the pixel
/// rectangle (left, top, width, height).
ScreenFit fit_to_rectangle(const Vec3& lo, const Vec3& hi, double left, double top, double width,
                           double height);

}  // namespace bcid::metrics
