// A rigid motion x' = R x + t (world frame, m) and its axis-angle form.
#pragma once

#include <bcid/core/types.hpp>

#include <vector>

namespace bcid::registration {

/// A rigid motion x' = rotation x + translation (m); rotation is proper (det +1).
struct RigidTransform {
    Mat3 rotation = Mat3::Identity();
    Vec3 translation = Vec3::Zero();

    /// The points (#P x 3, m) moved by the motion.
    [[nodiscard]] MatX3 apply(const MatX3& points) const;
    /// One point (m) moved by the motion.
    [[nodiscard]] Vec3 apply(const Vec3& point) const { return rotation * point + translation; }
    /// This motion after `first`: x -> this(first(x)).
    [[nodiscard]] RigidTransform after(const RigidTransform& first) const;
    /// The inverse motion.
    [[nodiscard]] RigidTransform inverse() const;
    /// Unit axis of the rotation (right-handed); the z axis for the identity.
    [[nodiscard]] Vec3 axis() const;
    /// Angle of the rotation about axis() (degrees, in [0, 180]).
    [[nodiscard]] double angle_deg() const;
};

/// The rigid motion that best carries the rows `rows` of `from` onto those of `to` (#P x 3, m; all
/// rows if empty) in least squares (Eigen's Umeyama, no scaling): a proper rotation.
RigidTransform best_fit(const MatX3& from, const MatX3& to, const std::vector<Index>& rows = {});

/// Angle (degrees, in [0, 180]) of the rotation a^T b taking rotation a to rotation b.
double rotation_distance_deg(const Mat3& a, const Mat3& b);

}  // namespace bcid::registration
