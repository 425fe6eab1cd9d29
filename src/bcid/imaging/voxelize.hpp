// Rasterising a tetrahedral mesh onto an image grid, and visiting the voxel centres inside it.
#pragma once

#include <bcid/imaging/image3.hpp>

#include <functional>
#include <string>

namespace bcid::imaging {

/// Calls visit(voxel, tet, b) for every voxel of `grid` whose centre lies in a tet of the mesh
/// (positions #V x 3 in m, tets #T x 4), with b the centre's barycentric coordinates in that
/// tet (b0 = 1 - b1 - b2 - b3). A centre on a face shared by two tets is visited once (the
/// first tet in order). Tets are visited in order, voxels of a tet in index order.
void for_each_voxel_in_mesh(const MatX3& positions, const MatX4i& tets, const Image3& grid,
                            const std::function<void(Index voxel, Index tet, const Vec4& b)>& visit);

/// The mesh as a label image on the grid of `like`: `value` where a voxel's centre lies inside
/// a tet, 0 elsewhere. Throws bcid::Error naming `what` if the mesh does not overlap the grid.
Image3 voxelize(const MatX3& positions, const MatX4i& tets, const Image3& like, float value,
                const std::string& what);

}  // namespace bcid::imaging
