// Signed distances to planes, oriented boxes and spheres.
#include <bcid/simulation/obstacles.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>
#include <cmath>

namespace bcid::simulation {

namespace {

SignedDistance box_distance(const BoxObstacle& box, const Vec3& x) {
    const Vec3 local = box.rotation.transpose() * (x - box.center);
    const Vec3 q = local.cwiseAbs() - box.half_extents;  // per-axis excess
    SignedDistance out;
    if ((q.array() > 0.0).any()) {
        // Outside: distance to the nearest point of the box.
        const Vec3 outside = q.cwiseMax(0.0);
        out.distance = outside.norm();
        Vec3 n_local = Vec3::Zero();
        for (int a = 0; a < 3; ++a)
            n_local[a] = outside[a] > 0.0 ? std::copysign(outside[a], local[a]) : 0.0;
        n_local /= out.distance;
        out.normal = box.rotation * n_local;
        // Over the axes with excess the distance is the Euclidean norm of the excess: a plane
        // beyond a face (no curvature), a cylinder around an edge, a sphere around a corner.
        Mat3 P = Mat3::Zero();
        for (int a = 0; a < 3; ++a) P(a, a) = outside[a] > 0.0 ? 1.0 : 0.0;
        out.hessian = box.rotation * ((P - n_local * n_local.transpose()) / out.distance) * box.rotation.transpose();
    } else {
        // Inside: the nearest face decides.
        int axis = 0;
        for (int a = 1; a < 3; ++a)
            if (q[a] > q[axis]) axis = a;
        out.distance = q[axis];
        Vec3 n_local = Vec3::Zero();
        n_local[axis] = local[axis] >= 0.0 ? 1.0 : -1.0;
        out.normal = box.rotation * n_local;
    }
    return out;
}

}  // namespace

SignedDistance signed_distance(const Obstacle& obstacle, const Vec3& x) {
    if (const auto* plane = std::get_if<PlaneObstacle>(&obstacle))
        return {(x - plane->point).dot(plane->normal), plane->normal};
    if (const auto* box = std::get_if<BoxObstacle>(&obstacle)) return box_distance(*box, x);
    const auto& sphere = std::get<SphereObstacle>(obstacle);
    const Vec3 d = x - sphere.center;
    const double len = d.norm();
    if (!(len > 0.0)) return {-sphere.radius, Vec3::UnitY(), Mat3::Zero()};
    const Vec3 n = d / len;
    return {len - sphere.radius, n, (Mat3::Identity() - n * n.transpose()) / len};
}

void check_obstacle(const Obstacle& obstacle, const std::string& where) {
    if (const auto* plane = std::get_if<PlaneObstacle>(&obstacle)) {
        if (!plane->point.allFinite() || !plane->normal.allFinite() || !(plane->normal.norm() > 0.0))
            fail("{}: a plane needs a finite point and a non-zero normal", where);
        if (std::abs(plane->normal.norm() - 1.0) > 1e-12) fail("{}: the plane normal must be unit", where);
    } else if (const auto* box = std::get_if<BoxObstacle>(&obstacle)) {
        if (!box->center.allFinite() || !box->half_extents.allFinite() ||
            !(box->half_extents.minCoeff() > 0.0))
            fail("{}: a box needs a finite centre and positive size", where);
        if ((box->rotation.transpose() * box->rotation - Mat3::Identity()).norm() > 1e-9 ||
            box->rotation.determinant() < 0.0)
            fail("{}: impossible box pose: the rotation is not a proper rotation", where);
    } else {
        const auto& s = std::get<SphereObstacle>(obstacle);
        if (!s.center.allFinite() || !(s.radius > 0.0) || !std::isfinite(s.radius))
            fail("{}: a sphere needs a finite centre and a positive radius", where);
    }
}

std::string obstacle_kind(const Obstacle& obstacle) {
    if (std::holds_alternative<PlaneObstacle>(obstacle)) return "plane";
    if (std::holds_alternative<BoxObstacle>(obstacle)) return "box";
    return "sphere";
}

}  // namespace bcid::simulation
