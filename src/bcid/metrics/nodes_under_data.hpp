// The true constraint nodes that lie under the data of a partial target: a true node with no
// data near it cannot be found by any method, so the floors are scored on the others.
#pragma once

#include <bcid/core/types.hpp>

#include <vector>

namespace bcid::metrics {

/// Distance (m) from each query (#Q x 3, m) to the data (data_positions, #D x 3, m): for a
/// point cloud (`data_faces` with 0 rows) the nearest of its points; for a surface (`data_faces`
/// #F x 3, any orientation, open or not) the nearest of its flat triangles and of the vertices
/// of its faces (a degenerate triangle, with a repeated vertex or (near) zero area, counts by
/// its vertices only; vertices of no face are ignored). #Q entries. Throws bcid::Error for data
/// without points, a non-finite point or a face index out of range.
VecX distance_to_data(const MatX3& queries, const MatX3& data_positions, const MatX3i& data_faces);

/// The nodes of `nodes` (indices into positions, #V x 3, m), in their order, whose distance to
/// the data (distance_to_data) is at most `tolerance` (m). Throws like distance_to_data, and for
/// a negative tolerance or an index out of range.
std::vector<Index> nodes_under_data(const MatX3& positions, const std::vector<Index>& nodes,
                                    const MatX3& data_positions, const MatX3i& data_faces,
                                    double tolerance);

}  // namespace bcid::metrics
