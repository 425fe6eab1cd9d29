// Rigid obstacles and rigid bodies: signed distance and outward normal at a point.
#pragma once

#include <bcid/core/types.hpp>

#include <array>
#include <string>
#include <variant>

namespace bcid::simulation {

/// The half-space (x - point) . normal <= 0 is solid; bodies stay on the side `normal` points to.
struct PlaneObstacle {
    Vec3 point = Vec3::Zero();
    Vec3 normal = Vec3::UnitY();  ///< unit
};

/// A box of any pose: centre (m), rotation (box frame to world), half extents (m).
struct BoxObstacle {
    Vec3 center = Vec3::Zero();
    Mat3 rotation = Mat3::Identity();
    Vec3 half_extents = Vec3::Ones();
};

/// A ball: centre (m) and radius (m).
struct SphereObstacle {
    Vec3 center = Vec3::Zero();
    double radius = 1.0;
};

using Obstacle = std::variant<PlaneObstacle, BoxObstacle, SphereObstacle>;

/// Signed distance (m, positive outside the obstacle) and the outward unit normal of the
/// obstacle's surface at the closest point (the direction in which the distance grows).
struct SignedDistance {
    double distance = 0.0;
    Vec3 normal = Vec3::UnitY();      ///< the gradient of the distance
    Mat3 hessian = Mat3::Zero();      ///< its second derivative (1/m): the obstacle's curvature
};

/// Signed distance of point x (m) to the obstacle.
SignedDistance signed_distance(const Obstacle& obstacle, const Vec3& x);

/// Throws bcid::Error, naming `where`, for a zero plane normal, a non-orthonormal or reflecting
/// box rotation, non-positive extents or radius, or non-finite values.
void check_obstacle(const Obstacle& obstacle, const std::string& where);

/// A rigid box with mass that moves by translation along its free axes (its rotation is fixed),
/// under gravity, and touches the deformable body's surface nodes.
struct RigidBox {
    std::string name = "body";
    BoxObstacle shape;                         ///< shape.center is the initial centre (m)
    double mass = 1.0;                         ///< kg
    std::array<bool, 3> free_axes{true, true, true};  ///< world x, y, z translations allowed
    double friction = 0.0;                     ///< Coulomb coefficient of its contacts (0: none)
};

/// A short description for messages ("plane", "box", "sphere").
std::string obstacle_kind(const Obstacle& obstacle);

}  // namespace bcid::simulation
