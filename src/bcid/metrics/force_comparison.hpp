// Comparison of identified boundary forces with the true ones: resultant force and moment,
// localisation of the significant nodes, and force directions (docs/metrics.md, "forces").
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/metrics/force_direction.hpp>
#include <bcid/metrics/force_localisation.hpp>

#include <vector>

namespace bcid::metrics {

/// Tolerances of compare_forces.
struct ForceComparisonOptions {
    double threshold_fraction = 0.05;  ///< significant: |F_i| >= this * max |F| of its own field
    double match_distance = 0.002;     ///< m: a node is found if one of the other set is this near
    double spread_radius = 0.002;      ///< m: neighbourhood of spread_forces for the directions
};

/// Resultant force and moment of a nodal force field.
struct ForceResultant {
    Vec3 force = Vec3::Zero();   ///< sum_i F_i (N)
    Vec3 moment = Vec3::Zero();  ///< sum_i (x_i - c) x F_i about the centre c (N m)
};

/// Resultant of nodal forces (#V x 3, N) at positions (#V x 3, m), moment about `centre` (m).
ForceResultant force_resultant(const MatX3& positions, const MatX3& forces, const Vec3& centre);

/// Area-weighted centroid (m) of the triangles (#F x 3, indices into positions #V x 3, m);
/// throws bcid::Error if their total area is zero.
Vec3 surface_centroid(const MatX3& positions, const MatX3i& faces);

/// All force figures of a registration against the truth.
struct ForceComparison {
    Vec3 centre = Vec3::Zero();  ///< truth boundary centroid, centre of the moments (m)
    ForceResultant truth;
    ForceResultant identified;
    double resultant_rel_error = 0.0;      ///< |R_i - R_t| / |R_t|; NaN if R_t = 0
    double moment_rel_error = 0.0;         ///< |M_i - M_t| / |M_t|; NaN if M_t = 0
    double moment_error_scaled = 0.0;      ///< |M_i - M_t| / sum_i |x_i - c| |F_t,i|; NaN if 0
    double truth_threshold = 0.0;          ///< significance threshold of the truth (N)
    double identified_threshold = 0.0;     ///< significance threshold of the identification (N)
    std::vector<Index> truth_significant;  ///< significant_nodes of the truth
    std::vector<Index> identified_significant;  ///< significant_nodes of the identification
    LocalisationScores localisation;            ///< over the truth positions
    DirectionComparison direction;              ///< over the truth boundary nodes and positions
};

/// Compares identified nodal forces (#V x 3, N; at registered positions, #V x 3, m) with the
/// truth (#V x 3, N; at truth positions #V x 3, m, with the truth boundary faces #F x 3).
/// Matching, spreading and neighbourhoods use the truth positions (the meshes share their
/// nodes). Throws bcid::Error for shapes that differ or options out of range.
ForceComparison compare_forces(const MatX3& truth_positions, const MatX3i& truth_faces,
                               const MatX3& truth_forces, const MatX3& registered_positions,
                               const MatX3& identified_forces,
                               const ForceComparisonOptions& options = {});

}  // namespace bcid::metrics
