// A 3D scalar image on an oriented grid, in world coordinates (metres, the scan's LPS frame).
#pragma once

#include <bcid/core/types.hpp>

#include <array>
#include <string>
#include <vector>

namespace bcid::imaging {

/// Voxel values on a regular grid: voxel (i, j, k) has its centre at
/// origin + direction * diag(spacing) * (i, j, k). World coordinates are metres in the patient
/// frame LPS (x to the patient's left, y posterior, z superior), as ITK and DICOM give them; the
/// image files hold millimetres (read_image and write_image convert).
struct Image3 {
    std::array<Index, 3> size{0, 0, 0};  ///< voxels along i, j, k
    Vec3 origin = Vec3::Zero();          ///< centre of voxel (0, 0, 0) (m)
    Vec3 spacing = Vec3::Ones();         ///< voxel size along i, j, k (m)
    Mat3 direction = Mat3::Identity();   ///< columns: world directions of the i, j and k axes
    std::vector<float> values;           ///< i fastest, then j, then k

    [[nodiscard]] Index num_voxels() const { return size[0] * size[1] * size[2]; }
    [[nodiscard]] Index linear_index(Index i, Index j, Index k) const {
        return i + size[0] * (j + size[1] * k);
    }
    [[nodiscard]] float at(Index i, Index j, Index k) const {
        return values[static_cast<std::size_t>(linear_index(i, j, k))];
    }
    /// Volume of one voxel (m^3).
    [[nodiscard]] double voxel_volume() const {
        return std::abs(direction.determinant()) * spacing.prod();
    }
};

/// The affine map between continuous voxel indices and world positions of a grid.
struct GridTransform {
    Mat3 index_to_world;  ///< direction * diag(spacing)
    Mat3 world_to_index;  ///< its inverse
    Vec3 origin;

    explicit GridTransform(const Image3& image);
    [[nodiscard]] Vec3 world(const Vec3& ijk) const { return origin + index_to_world * ijk; }
    [[nodiscard]] Vec3 index(const Vec3& x) const { return world_to_index * (x - origin); }
};

/// An empty image (all zeros) on the grid of `like`.
Image3 image_like(const Image3& like, float value = 0.0f);

/// Throws bcid::Error naming `what` unless `image` is usable: positive sizes, values of the
/// right count and finite, positive finite spacing, an invertible finite direction.
void check_image(const Image3& image, const std::string& what);

/// Grids whose voxel centres lie within this share of a voxel of each other are one grid: a
/// NIfTI stores its geometry in single precision, so the same grid written as NIfTI and as NRRD
/// comes back a few micrometres apart.
inline constexpr double kSameGridVoxels = 1e-2;

/// Whether `a` and `b` share a grid: the same size, and every voxel centre of one within
/// `tolerance` times the smallest spacing of the other's.
bool same_grid(const Image3& a, const Image3& b, double tolerance = kSameGridVoxels);

/// Throws bcid::Error "`what_a` and `what_b`: the grids differ (...)" naming what differs,
/// unless same_grid(a, b).
void check_same_grid(const Image3& a, const std::string& what_a, const Image3& b,
                     const std::string& what_b);

/// Up to `most` distinct non-zero label values of `labels`, ascending (for error messages).
std::string labels_present(const Image3& labels, int most = 10);

/// Throws bcid::Error naming `what` for label 0, the background by every format's convention
/// (its "surface" would be the image's border and the organ's surface together).
void check_not_background(int label, const std::string& what);

/// The value at continuous index `ijk` by trilinear interpolation, `outside` beyond half a voxel
/// past the outermost voxel centres (as ITK's interpolators; within it the border voxels' values
/// extend).
float sample_linear(const Image3& image, const Vec3& ijk, float outside);

/// The value of the voxel nearest continuous index `ijk`, `outside` beyond the grid.
float sample_nearest(const Image3& image, const Vec3& ijk, float outside);

}  // namespace bcid::imaging
