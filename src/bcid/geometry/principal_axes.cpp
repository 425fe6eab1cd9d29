// Principal axes by the symmetric eigen-decomposition of the covariance. A triangle (a, b, c)
// of area A has first moment A (a + b + c) / 3 and second moment A / 12 (a a^T + b b^T + c c^T
// + s s^T) with s = a + b + c (uniform density over the triangle).
#include <bcid/geometry/principal_axes.hpp>

#include <bcid/core/error.hpp>

#include <Eigen/Eigenvalues>

namespace bcid::geometry {

namespace {
// Axes from the (weighted) mean and second moment about `origin` (m), total weight 1; moments
// are taken about a point near the shape so that the subtraction loses no digits.
PrincipalAxes from_moments(const Vec3& origin, const Vec3& mean, const Mat3& second) {
    const Mat3 covariance = second - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(covariance);
    PrincipalAxes out;
    out.centroid = origin + mean;
    // Eigen sorts increasingly; largest first, and a right-handed frame.
    for (int k = 0; k < 3; ++k) {
        out.axes.col(k) = eig.eigenvectors().col(2 - k);
        out.moments[k] = eig.eigenvalues()[2 - k];
    }
    out.axes.col(2) = out.axes.col(0).cross(out.axes.col(1));
    return out;
}
}  // namespace

PrincipalAxes principal_axes(const MatX3& points) {
    if (points.rows() == 0) fail("principal axes: no points");
    const Vec3 origin = points.colwise().mean().transpose();
    const MatX3 centred = points.rowwise() - origin.transpose();
    const Mat3 second = centred.transpose() * centred / static_cast<double>(points.rows());
    return from_moments(origin, Vec3::Zero(), second);
}

PrincipalAxes principal_axes(const MatX3& positions, const MatX3i& faces) {
    const Vec3 origin = positions.colwise().mean().transpose();
    Vec3 first = Vec3::Zero();
    Mat3 second = Mat3::Zero();
    double area = 0.0;
    for (Index f = 0; f < faces.rows(); ++f) {
        const Vec3 a = positions.row(faces(f, 0)).transpose() - origin;
        const Vec3 b = positions.row(faces(f, 1)).transpose() - origin;
        const Vec3 c = positions.row(faces(f, 2)).transpose() - origin;
        const double A = 0.5 * (b - a).cross(c - a).norm();
        const Vec3 s = a + b + c;
        area += A;
        first += A / 3.0 * s;
        second += A / 12.0 *
                  (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
    }
    if (!(area > 0.0)) fail("principal axes: the surface of {} faces has no area", faces.rows());
    return from_moments(origin, first / area, second / area);
}

}  // namespace bcid::geometry
