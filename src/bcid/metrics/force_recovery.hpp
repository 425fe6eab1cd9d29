// Whether the identification recovers the true constraint forces where they act: the force
// near the true constraint nodes and the balance of each truth region, with lengths relative
// to the organ's size, optionally restricted to the nodes under a partial target's data.
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/mesh/surface_mesh.hpp>
#include <bcid/metrics/force_balance.hpp>
#include <bcid/metrics/force_near_truth.hpp>

#include <optional>

namespace bcid::metrics {

/// Lengths of force_recovery, as fractions of the organ's size.
struct ForceRecoveryOptions {
    double near_fraction = 0.05;            ///< d: near a true node within this * size
    double data_tolerance_fraction = 0.02;  ///< a true node is under the data within this * size
    double significant_share = 0.05;        ///< region_balance: significant regions, of the largest
};

/// Force near the truth and balance of the truth regions.
struct ForceRecovery {
    double size = 0.0;            ///< bounding-box diagonal of the truth positions (m)
    double near_distance = 0.0;   ///< d = near_fraction * size (m)
    Index truth_nodes = 0;        ///< true constraint nodes (F_t != 0, or fixed by truth_kinds)
    bool under_data = false;      ///< restricted to the nodes under the data
    double data_tolerance = 0.0;  ///< data_tolerance_fraction * size (m); 0 without data
    Index kept_truth_nodes = 0;   ///< true nodes kept (all of them without data)
    ForceNearTruth near;          ///< around the kept true nodes
    RegionBalances regions;       ///< the regions of the kept true nodes, balanced
    GlobalBalance global;         ///< over every node, whatever the data
};

/// Force recovery of identified nodal forces (#V x 3, N) against the truth's (#V x 3, N), both
/// compared at the truth positions (#V x 3, m; the meshes share their nodes): the true
/// constraint nodes (F_t != 0, and every node that `truth_kinds` marks fixed, 1, whatever its
/// reaction), those within data_tolerance of `data` if given (a target: its
/// points, and faces unless it is a point cloud; distance_to_data), are split into regions over
/// the edges of the truth's tetrahedra (`truth_tets`, #T x 4: interior constraint nodes of a
/// clamped half-space are in the region of the surface nodes held with them, so that a region's
/// truth resultant is its support's whole reaction) and, if `truth_kinds` (#V) is not empty, by
/// kind; then force_near_truth and region_balance around them with d, and global_balance over
/// every node. Throws bcid::Error for shapes that differ or options out of range.
ForceRecovery force_recovery(const MatX3& truth_positions, const MatX4i& truth_tets,
                             const MatX3& truth_forces, const VecXi& truth_kinds,
                             const MatX3& identified_forces,
                             const ForceRecoveryOptions& options = {},
                             const std::optional<mesh::SurfaceMesh>& data = std::nullopt);

}  // namespace bcid::metrics
