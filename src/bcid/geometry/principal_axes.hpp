// Centroid and principal axes (eigenvectors of the second moments about the centroid) of a
// point set or of a triangle surface.
#pragma once

#include <bcid/core/types.hpp>

namespace bcid::geometry {

/// Centroid, principal directions and second moments of a shape.
struct PrincipalAxes {
    Vec3 centroid = Vec3::Zero();  ///< (m)
    Mat3 axes =
        Mat3::Identity();  ///< columns: unit principal directions, largest moment first; det +1
    Vec3 moments = Vec3::Zero();  ///< second moments along the axes (m^2), decreasing
};

/// Principal axes of points (#P x 3, m), each of equal weight. Throws bcid::Error if empty.
PrincipalAxes principal_axes(const MatX3& points);

/// Principal axes of the triangle surface positions (#V x 3, m), faces (#F x 3), weighted by
/// area (exact moments of the triangles, whatever the triangulation). Throws bcid::Error if
/// the total area is zero.
PrincipalAxes principal_axes(const MatX3& positions, const MatX3i& faces);

}  // namespace bcid::geometry
