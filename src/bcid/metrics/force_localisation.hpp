// Where the forces are: the nodes carrying significant force in each field, and how well the
// identified set finds the true one (precision, recall, F1 with a matching distance).
#pragma once

#include <bcid/core/types.hpp>

#include <vector>

namespace bcid::metrics {

/// Nodes i (ascending) with |F_i| > 0 and |F_i| >= fraction * max_j |F_j|, for nodal forces
/// (#V x 3, N); empty if every force is zero. Throws bcid::Error unless 0 <= fraction <= 1.
std::vector<Index> significant_nodes(const MatX3& forces, double fraction);

/// Localisation scores of an identified node set against the true one.
struct LocalisationScores {
    Index truth_nodes = 0;       ///< |T|
    Index identified_nodes = 0;  ///< |I|
    Index matched = 0;           ///< identified nodes with a true node within the distance
    Index recalled = 0;          ///< true nodes with an identified node within the distance
    double precision = 0.0;      ///< matched / |I|; NaN if I is empty
    double recall = 0.0;         ///< recalled / |T|; NaN if T is empty
    double f1 = 0.0;             ///< 2 P R / (P + R); 0 if P or R is 0, else NaN if one is NaN
};

/// Scores of identified nodes against true nodes (indices into positions, #V x 3, m): a node of
/// one set counts if a node of the other set lies within `match_distance` (m, Euclidean, <=).
/// With match_distance = 0 this is the plain set intersection. Throws bcid::Error for a negative
/// distance or an index out of range.
LocalisationScores localisation_scores(const MatX3& positions, const std::vector<Index>& truth,
                                       const std::vector<Index>& identified, double match_distance);

}  // namespace bcid::metrics
