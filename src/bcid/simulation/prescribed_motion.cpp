// Prescribed rigid motions along the load path.
#include <bcid/simulation/prescribed_motion.hpp>

#include <bcid/core/error.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>

namespace bcid::simulation {

namespace {
double radians(double deg) { return deg * std::numbers::pi / 180.0; }
}  // namespace

bool PrescribedMotion::is_identity() const { return translation.isZero(0.0) && angle_deg == 0.0; }

Mat3 PrescribedMotion::rotation(double t) const {
    if (angle_deg == 0.0) return Mat3::Identity();
    return Eigen::AngleAxisd(t * radians(angle_deg), axis.normalized()).toRotationMatrix();
}

Vec3 PrescribedMotion::apply(const Vec3& x, double t) const {
    return center + rotation(t) * (x - center) + t * translation;
}

double PrescribedMotion::path_length(const Vec3& x) const {
    const Vec3 a = axis.normalized();
    const Vec3 r = (x - center) - (x - center).dot(a) * a;  // distance to the axis
    return translation.norm() + std::abs(radians(angle_deg)) * r.norm();
}

Obstacle moved(const Obstacle& obstacle, const PrescribedMotion& motion, double t) {
    if (motion.is_identity()) return obstacle;
    const Mat3 R = motion.rotation(t);
    if (const auto* plane = std::get_if<PlaneObstacle>(&obstacle))
        return PlaneObstacle{motion.apply(plane->point, t), R * plane->normal};
    if (const auto* box = std::get_if<BoxObstacle>(&obstacle))
        return BoxObstacle{motion.apply(box->center, t), R * box->rotation, box->half_extents};
    const auto& sphere = std::get<SphereObstacle>(obstacle);
    return SphereObstacle{motion.apply(sphere.center, t), sphere.radius};
}

Vec3 reference_point(const Obstacle& obstacle) {
    if (const auto* plane = std::get_if<PlaneObstacle>(&obstacle)) return plane->point;
    if (const auto* box = std::get_if<BoxObstacle>(&obstacle)) return box->center;
    return std::get<SphereObstacle>(obstacle).center;
}

double obstacle_radius(const Obstacle& obstacle) {
    if (std::holds_alternative<PlaneObstacle>(obstacle)) return 0.0;
    if (const auto* box = std::get_if<BoxObstacle>(&obstacle)) return box->half_extents.norm();
    return std::get<SphereObstacle>(obstacle).radius;
}

void check_motion(const PrescribedMotion& motion, const std::string& where) {
    if (!motion.translation.allFinite() || !motion.center.allFinite() || !std::isfinite(motion.angle_deg) ||
        !motion.axis.allFinite())
        fail("{}: the motion must be finite", where);
    if (motion.angle_deg != 0.0 && !(motion.axis.norm() > 0.0))
        fail("{}: the rotation axis of the motion must be non-zero", where);
}

}  // namespace bcid::simulation
