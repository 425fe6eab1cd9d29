// Merging coincident vertices of a triangle surface, found on a hash grid (O(#V) expected).
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/mesh/surface_mesh.hpp>

#include <vector>

namespace bcid::mesh {

/// For each of the positions (#V x 3, m; finite), the smallest index of an earlier vertex kept
/// as a representative within `tolerance` (m) of it, or its own index if there is none (it is
/// then a representative). 0 merges exactly coincident vertices only.
std::vector<int> coincident_representatives(const MatX3& positions, double tolerance);

/// The surface with each vertex replaced by its representative: positions (#V' x 3) are the
/// representatives in their input order (unused ones kept), faces renumbered. Repeated vertices
/// that merging creates inside a triangle are left for the caller.
SurfaceMesh merge_coincident_vertices(const SurfaceMesh& surface, double tolerance);

}  // namespace bcid::mesh
