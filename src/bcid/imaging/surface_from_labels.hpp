// The boundary of a label in a label image as a closed, outward, smooth triangle surface.
#pragma once

#include <bcid/imaging/image3.hpp>
#include <bcid/mesh/surface_mesh.hpp>

#include <string>

namespace bcid::imaging {

/// Smoothing and decimation of a label's surface.
struct LabelSurfaceOptions {
    int smoothing_iterations = 20;  ///< windowed-sinc iterations (0: the staircase surface)
    double pass_band = 0.05;         ///< windowed-sinc pass band, in (0, 2): smaller is smoother
    Index target_triangles = 0;      ///< > 0: decimated (quadric) to about this many triangles
};

/// What the surface came out as.
struct LabelSurfaceReport {
    Index label_voxels = 0;
    Index triangles = 0;
    Index vertices = 0;
    Index components = 0;
    double volume = 0.0;  ///< enclosed by the surface (m^3)
};

/// The boundary of the voxels of `labels` equal to `label`: discrete flying edges (VTK) on the
/// label's mask padded by one voxel of background (closed even where the label touches the
/// border), windowed-sinc smoothing, optional quadric decimation, every component oriented
/// outward; in world coordinates (m, the image's LPS frame, oblique grids honoured). Throws
/// bcid::Error naming `what` if the label is absent or the options are out of range.
mesh::SurfaceMesh surface_from_labels(const Image3& labels, int label,
                                      const LabelSurfaceOptions& options, const std::string& what,
                                      LabelSurfaceReport* report = nullptr);

}  // namespace bcid::imaging
