// Choice of the figures' camera from the shape of the surface and the direction of its forces.
#include <bcid/metrics/figure_view.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bcid::metrics {

namespace {

// Flips v so that its largest world component is positive (stable, readable orientation).
Vec3 canonical_sign(const Vec3& v) {
    Index k = 0;
    v.cwiseAbs().maxCoeff(&k);
    return v[k] < 0.0 ? Vec3(-v) : v;
}

}  // namespace

View choose_view(const MatX3& positions, const MatX3& forces, double azimuth_deg,
                 double elevation_deg) {
    Vec3 right = Vec3::UnitX();
    Vec3 second = Vec3::UnitY();
    if (positions.rows() > 1) {
        const Vec3 mean = positions.colwise().mean();
        const MatX3 centred = positions.rowwise() - mean.transpose();
        const Eigen::SelfAdjointEigenSolver<Mat3> pca(centred.transpose() * centred);
        if (pca.eigenvalues()[2] > 0.0) {  // ascending order: column 2 is the longest axis
            right = canonical_sign(pca.eigenvectors().col(2));
            second = canonical_sign(pca.eigenvectors().col(1));
        }
    }
    // Force tensor restricted to the plane across `right`: its main direction is `up`.
    const Mat3 across = Mat3::Identity() - right * right.transpose();
    const Mat3 tensor = across * (forces.transpose() * forces) * across;
    Vec3 up = second;
    const Eigen::SelfAdjointEigenSolver<Mat3> fe(tensor);
    if (fe.eigenvalues()[2] > 1e-12 * std::max(1.0, tensor.norm())) up = fe.eigenvectors().col(2);
    up = (up - up.dot(right) * right).normalized();
    const Vec3 resultant = forces.rows() ? Vec3(forces.colwise().sum()) : Vec3::Zero();
    if (std::abs(resultant.dot(up)) > 1e-12 * std::max(1e-300, resultant.norm()))
        up = resultant.dot(up) < 0.0 ? Vec3(-up) : up;
    else
        up = canonical_sign(up);
    Vec3 toward = right.cross(up);

    const double az = azimuth_deg * std::numbers::pi / 180.0;
    const double el = elevation_deg * std::numbers::pi / 180.0;
    const Vec3 r1 = std::cos(az) * right + std::sin(az) * toward;
    const Vec3 t1 = -std::sin(az) * right + std::cos(az) * toward;
    View view;
    view.right = r1;
    view.toward = std::cos(el) * t1 + std::sin(el) * up;
    view.up = -std::sin(el) * t1 + std::cos(el) * up;
    return view;
}

Vec3 to_view(const View& view, const Vec3& x) {
    return {view.right.dot(x), view.up.dot(x), view.toward.dot(x)};
}

ScreenFit fit_to_rectangle(const Vec3& lo, const Vec3& hi, double left, double top, double width,
                           double height) {
    const double dx = std::max(hi.x() - lo.x(), 1e-300);
    const double dy = std::max(hi.y() - lo.y(), 1e-300);
    ScreenFit fit;
    fit.scale = std::min(width / dx, height / dy);
    fit.x0 = left + 0.5 * width - fit.scale * 0.5 * (lo.x() + hi.x());
    fit.y0 = top + 0.5 * height + fit.scale * 0.5 * (lo.y() + hi.y());
    return fit;
}

}  // namespace bcid::metrics
