// Axis-aligned bounding boxes (m), the bounding volume of the BVH.
#pragma once

#include <bcid/core/types.hpp>

#include <limits>

namespace bcid::geometry {

/// Axis-aligned box [lower, upper] (m); the default box is empty (lower = +inf, upper = -inf).
struct Aabb {
    Vec3 lower = Vec3::Constant(std::numeric_limits<double>::infinity());
    Vec3 upper = Vec3::Constant(-std::numeric_limits<double>::infinity());

    /// Grows the box to contain the point p (m).
    void expand(const Vec3& p) {
        lower = lower.cwiseMin(p);
        upper = upper.cwiseMax(p);
    }
    /// Grows the box to contain the box b.
    void expand(const Aabb& b) {
        lower = lower.cwiseMin(b.lower);
        upper = upper.cwiseMax(b.upper);
    }
    /// True if the box contains no point.
    [[nodiscard]] bool empty() const { return (lower.array() > upper.array()).any(); }
    /// Centre of the box (m).
    [[nodiscard]] Vec3 center() const { return 0.5 * (lower + upper); }
};

/// Squared distance (m^2) from q (m) to the closest point of the box: 0 inside, +inf if empty.
inline double squared_distance(const Aabb& box, const Vec3& q) {
    return (box.lower - q).cwiseMax(q - box.upper).cwiseMax(0.0).squaredNorm();
}

}  // namespace bcid::geometry
