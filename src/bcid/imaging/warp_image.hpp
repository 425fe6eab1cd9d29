// Resampling an image through the deformation of a registered mesh.
#pragma once

#include <bcid/imaging/image3.hpp>

#include <string>

namespace bcid::imaging {

enum class Interpolation {
    Linear,   ///< trilinear: intensities
    Nearest,  ///< nearest voxel: labels
};

struct WarpOptions {
    Interpolation interpolation = Interpolation::Linear;
    float outside = 0.0f;         ///< value where the source point falls outside the image
    Index neighbours = 8;         ///< surface nodes averaged for the displacement outside the mesh
};

struct WarpReport {
    Index inside_voxels = 0;   ///< output voxels inside the registered mesh
    Index outside_voxels = 0;  ///< output voxels moved by the extended displacement
};

/// `image` (on the source side) resampled onto the grid of `reference` through the deformation
/// that maps the source mesh (`source_positions`) to the registered one (`registered_positions`,
/// same `tets`): an output voxel centre x inside registered tet t with barycentric coordinates
/// b samples `image` at sum_i b_i S_i (S: the tet's source corners). Outside the registered mesh
/// the displacement u = R - S is extended by inverse-distance weighting (power 2) of the
/// displacements of the `neighbours` registered boundary nodes nearest to x, and x samples at
/// x - u(x): continuous across the registered surface at its nodes, the organ's motion carried
/// into its surroundings, fading to the mean motion of the nearest part of the surface. Throws
/// bcid::Error naming `what` on meshes that do not match or images that are not valid.
Image3 warp_image(const MatX3& source_positions, const MatX3& registered_positions,
                  const MatX4i& tets, const Image3& image, const Image3& reference,
                  const WarpOptions& options, const std::string& what,
                  WarpReport* report = nullptr);

}  // namespace bcid::imaging
