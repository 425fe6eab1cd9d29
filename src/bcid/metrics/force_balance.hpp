// Whether the identified forces balance the true ones: overall (they carry the same applied
// loads) and region by region (each support or contact carries its own share).
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/metrics/constraint_regions.hpp>

#include <vector>

namespace bcid::metrics {

/// Below this (N) a truth's total nodal force magnitude counts as zero in global_balance.
inline constexpr double kTinyForce = 1e-300;

/// Resultants of the whole fields.
struct GlobalBalance {
    Vec3 truth_resultant = Vec3::Zero();       ///< sum_i F_t,i (N)
    Vec3 identified_resultant = Vec3::Zero();  ///< sum_i F_r,i (N)
    double truth_magnitude = 0.0;              ///< sum_i |F_t,i| (N)
    double rel_error = 0.0;  ///< |sum F_r - sum F_t| / max(sum_i |F_t,i|, kTinyForce)
};

/// Global balance of identified forces against the truth's (both #V x 3, N; with gravity the
/// truth's constraint forces carry the weight). Throws bcid::Error for shapes that differ.
GlobalBalance global_balance(const MatX3& truth_forces, const MatX3& identified_forces);

/// One truth region and the identified force counted for it.
struct RegionBalance {
    ConstraintRegion region;
    Vec3 centroid = Vec3::Zero();              ///< mean position of the region's nodes (m)
    Vec3 truth_resultant = Vec3::Zero();       ///< sum of F_t over the region's nodes (N)
    Vec3 identified_resultant = Vec3::Zero();  ///< sum of F_r over the nodes counted for it (N)
    Index identified_nodes = 0;                ///< nodes with F_r != 0 counted for it
    double share = 0.0;      ///< |R_t| / the largest |R_t| of all regions; NaN if that is 0
    double rel_error = 0.0;  ///< |R_r - R_t| / |R_t|; NaN if R_t = 0
};

/// Balance of every truth region.
struct RegionBalances {
    std::vector<RegionBalance> regions;  ///< largest |R_t| first (ties: input order)
    double distance = 0.0;               ///< d (m)
    double significant_share = 0.0;      ///< regions with share >= this are significant
    Index significant_regions = 0;
    double worst_rel_error = 0.0;   ///< largest rel_error of the significant regions; NaN if none
    Index worst_region = -1;        ///< its index in `regions`; -1 if none
    double unassigned_force = 0.0;  ///< |F_r| summed over the nodes counted for no region (N)
};

/// For each region (nodes indexing positions, #V x 3, m: the truth's), the truth resultant and
/// the resultant of the identified forces (#V x 3, N) at the nodes within `distance` (m, <=) of
/// the region's nodes; a node near several regions is counted for the nearest only (the one of
/// its nearest region node). Regions whose |R_t| is at least `significant_share` of the largest
/// are significant. Throws bcid::Error for shapes that differ, a negative distance, a share
/// outside [0, 1], an index out of range or a node in two regions.
RegionBalances region_balance(const MatX3& positions, const std::vector<ConstraintRegion>& regions,
                              const MatX3& truth_forces, const MatX3& identified_forces,
                              double distance, double significant_share = 0.05);

}  // namespace bcid::metrics
