// Rigid pre-alignment of a target surface onto the source surface by iterative closest points.
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/mesh/surface_mesh.hpp>

namespace bcid::registration {

/// A rigid motion x' = rotation x + translation (m).
struct RigidTransform {
    Mat3 rotation = Mat3::Identity();
    Vec3 translation = Vec3::Zero();

    [[nodiscard]] MatX3 apply(const MatX3& points) const;
};

/// Outcome of the ICP.
struct AlignmentResult {
    RigidTransform transform;     ///< moves the target onto the source
    Index iterations = 0;
    double rms_distance = 0.0;    ///< final RMS distance of the target points to the source (m)
    double initial_rms_distance = 0.0;
};

/// Point-to-point ICP (closest points on the flat source surface, Kabsch fit each iteration),
/// started from the centroid alignment, until the RMS distance changes by less than 1e-10 of the
/// source size or after max_iterations.
AlignmentResult align_rigidly(const mesh::SurfaceMesh& target, const mesh::SurfaceMesh& source,
                              Index max_iterations = 100);

}  // namespace bcid::registration
