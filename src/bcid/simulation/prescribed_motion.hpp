// Rigid motions prescribed along the load path: fixed nodes moved (an end pushed, a face turned)
// and obstacles moved (an indenter), ramped with the load factor t in [0, 1].
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/simulation/obstacles.hpp>

namespace bcid::simulation {

/// The rigid motion x -> center + R(t angle) (x - center) + t translation at load factor t; the
/// identity at t = 0, the full motion at t = 1. R(a) turns by a about `axis`.
struct PrescribedMotion {
    Vec3 translation = Vec3::Zero();  ///< at t = 1 (m)
    Vec3 axis = Vec3::UnitZ();        ///< unit axis of the rotation
    double angle_deg = 0.0;           ///< rotation at t = 1 (degrees)
    Vec3 center = Vec3::Zero();       ///< a point of the rotation axis, at rest (m)

    /// True when the motion moves nothing.
    [[nodiscard]] bool is_identity() const;
    /// R(t angle), world frame.
    [[nodiscard]] Mat3 rotation(double t) const;
    /// Where the point x (at rest, m) is at load factor t (m).
    [[nodiscard]] Vec3 apply(const Vec3& x, double t) const;
    /// Length of the path of the point x (m) from t = 0 to 1: |translation| + |angle| r (an upper
    /// bound; r the distance of x to the centre).
    [[nodiscard]] double path_length(const Vec3& x) const;
};

/// The obstacle moved by `motion` at load factor t: a plane's point and normal, a box's centre
/// and rotation, a sphere's centre.
Obstacle moved(const Obstacle& obstacle, const PrescribedMotion& motion, double t);

/// A point that moves with the obstacle, for path lengths: plane point, box or sphere centre (m).
Vec3 reference_point(const Obstacle& obstacle);

/// A characteristic radius of the obstacle for path lengths (m): a box's half diagonal, a
/// sphere's radius, 0 for a plane.
double obstacle_radius(const Obstacle& obstacle);

/// Throws bcid::Error, naming `where`, for a non-finite motion or a zero rotation axis.
void check_motion(const PrescribedMotion& motion, const std::string& where);

}  // namespace bcid::simulation
