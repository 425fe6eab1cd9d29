// Rigid motions: composition, inverse and the axis-angle form (through Eigen's AngleAxis,
// which goes through the quaternion and so stays accurate near 0 and 180 degrees).
#include <bcid/registration/rigid_transform.hpp>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <numbers>

namespace bcid::registration {

MatX3 RigidTransform::apply(const MatX3& points) const {
    MatX3 out = points * rotation.transpose();
    out.rowwise() += translation.transpose();
    return out;
}

RigidTransform RigidTransform::after(const RigidTransform& first) const {
    return {rotation * first.rotation, rotation * first.translation + translation};
}

RigidTransform best_fit(const MatX3& from, const MatX3& to, const std::vector<Index>& rows) {
    const Index n = rows.empty() ? from.rows() : static_cast<Index>(rows.size());
    Eigen::Matrix3Xd a(3, n), b(3, n);
    for (Index k = 0; k < n; ++k) {
        const Index r = rows.empty() ? k : rows[static_cast<size_t>(k)];
        a.col(k) = from.row(r).transpose();
        b.col(k) = to.row(r).transpose();
    }
    const Eigen::Matrix4d t = Eigen::umeyama(a, b, false);
    return {t.topLeftCorner<3, 3>(), t.topRightCorner<3, 1>()};
}

RigidTransform RigidTransform::inverse() const {
    return {rotation.transpose(), -(rotation.transpose() * translation)};
}

Vec3 RigidTransform::axis() const {
    const Eigen::AngleAxisd a(rotation);
    return a.angle() > 0.0 ? a.axis() : Vec3::UnitZ();
}

double RigidTransform::angle_deg() const {
    return Eigen::AngleAxisd(rotation).angle() * 180.0 / std::numbers::pi;
}

double rotation_distance_deg(const Mat3& a, const Mat3& b) {
    return RigidTransform{a.transpose() * b, Vec3::Zero()}.angle_deg();
}

}  // namespace bcid::registration
