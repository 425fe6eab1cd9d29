// Reading the constraint forces at equilibrium as boundary conditions: nodal forces, force
// densities, and the connected surface regions where they are significant (method.md).
#pragma once

#include <bcid/core/types.hpp>

#include <string>
#include <vector>

namespace bcid::registration {

/// Forces on the FE boundary.
struct SurfaceForces {
    MatX3 force;          ///< (#V x 3) nodal constraint force J^T lambda (N); zero off the surface
    VecX area;            ///< (#V) area share: a third of the incident boundary triangles (m^2)
    MatX3 normal;         ///< (#V x 3) angle-weighted outward vertex normals (unit; zero inside)
    MatX3 force_density;  ///< (#V x 3) force / area (Pa); zero off the surface
};

/// Area shares, normals and force densities of nodal forces (#V x 3, N) on the boundary faces
/// (#F x 3, volume node indices, outward) at positions (#V x 3, m).
SurfaceForces surface_forces(const MatX3& positions, const MatX3i& boundary_faces,
                             const MatX3& nodal_force);

/// When a node's force counts as significant, and how a region is labelled.
struct RegionOptions {
    /// Significant when |force density| >= relative_threshold * max |force density| ...
    double relative_threshold = 0.05;
    /// ... and >= this (Pa).
    double absolute_threshold = 0.0;
    /// push (pull) when at least this fraction of the region's force magnitude points into (out
    /// of) the body; mixed otherwise.
    double kind_fraction = 0.9;
};

/// One identified boundary condition: a connected patch of significant surface force.
struct BoundaryRegion {
    std::vector<Index> nodes;  ///< volume node indices
    double area = 0.0;         ///< m^2
    Vec3 centroid = Vec3::Zero();   ///< area-weighted (m)
    Vec3 resultant = Vec3::Zero();  ///< sum of nodal forces (N)
    double mean_pressure = 0.0;     ///< -sum F . n / area (Pa): > 0 pushes into the body
    std::string kind;               ///< "push", "pull" or "mixed"
};

/// The connected regions (over the edges of the boundary faces) of nodes with significant
/// force, largest resultant first.
std::vector<BoundaryRegion> identify_regions(const SurfaceForces& forces, const MatX3& positions,
                                             const MatX3i& boundary_faces,
                                             const RegionOptions& options);

/// True for the nodes whose force is significant by `options` (#V).
std::vector<char> significant_nodes(const SurfaceForces& forces, const RegionOptions& options);

}  // namespace bcid::registration
