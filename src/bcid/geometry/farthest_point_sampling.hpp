// Farthest-point sampling: a subset of a point set spread evenly over it, whatever its density.
#pragma once

#include <bcid/core/types.hpp>

#include <vector>

namespace bcid::geometry {

/// Indices of min(count, #P) of the points (#P x 3, m): first the point farthest from the
/// centroid, then each time the point farthest from those chosen (lowest index on ties), so
/// the subset covers the set evenly even where it is sampled densely. All indices in order if
/// count >= #P; deterministic; O(#P count).
std::vector<Index> farthest_point_sampling(const MatX3& points, Index count);

}  // namespace bcid::geometry
