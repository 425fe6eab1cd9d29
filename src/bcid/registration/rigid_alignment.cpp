// ICP with the Kabsch (SVD) fit.
#include <bcid/registration/rigid_alignment.hpp>

#include <bcid/geometry/pn_surface.hpp>

#include <Eigen/SVD>

#include <cmath>
#include <limits>

namespace bcid::registration {

MatX3 RigidTransform::apply(const MatX3& points) const {
    MatX3 out = points * rotation.transpose();
    out.rowwise() += translation.transpose();
    return out;
}

namespace {
// Best rotation and translation taking points a onto b (rows matched), by SVD.
RigidTransform kabsch(const MatX3& a, const MatX3& b) {
    const Vec3 ca = a.colwise().mean().transpose(), cb = b.colwise().mean().transpose();
    const Mat3 H = (a.rowwise() - ca.transpose()).transpose() * (b.rowwise() - cb.transpose());
    const Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Mat3 D = Mat3::Identity();
    D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
    RigidTransform t;
    t.rotation = svd.matrixV() * D * svd.matrixU().transpose();
    t.translation = cb - t.rotation * ca;
    return t;
}

double rms(const MatX3& a, const MatX3& b) { return std::sqrt((a - b).rowwise().squaredNorm().mean()); }
}  // namespace

AlignmentResult align_rigidly(const mesh::SurfaceMesh& target, const mesh::SurfaceMesh& source,
                              Index max_iterations) {
    geometry::PnSurfaceOptions flat;
    flat.kind = geometry::SurfaceKind::Flat;
    const geometry::PnSurface surface(source.positions, source.faces, flat);
    const double size = (source.positions.colwise().maxCoeff() - source.positions.colwise().minCoeff()).norm();
    AlignmentResult out;
    out.transform.translation = (source.positions.colwise().mean() - target.positions.colwise().mean()).transpose();
    const auto closest = [&](const MatX3& points) {
        MatX3 c(points.rows(), 3);
        const auto cps = surface.closest_points(points);
        for (Index i = 0; i < points.rows(); ++i) c.row(i) = cps[static_cast<size_t>(i)].point.transpose();
        return c;
    };
    MatX3 moved = out.transform.apply(target.positions);
    out.initial_rms_distance = rms(target.positions, closest(target.positions));
    double previous = std::numeric_limits<double>::infinity();
    for (Index it = 1; it <= max_iterations; ++it) {
        const MatX3 c = closest(moved);
        out.rms_distance = rms(moved, c);
        out.iterations = it;
        if (std::abs(previous - out.rms_distance) <= 1e-10 * size) break;
        previous = out.rms_distance;
        out.transform = kabsch(target.positions, c);
        moved = out.transform.apply(target.positions);
    }
    out.rms_distance = rms(moved, closest(moved));
    return out;
}

}  // namespace bcid::registration
