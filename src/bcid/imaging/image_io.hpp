// Reading and writing images (NIfTI .nii/.nii.gz, NRRD .nrrd/.nhdr, MetaImage .mha/.mhd)
// through ITK, with spacing, origin and direction.
#pragma once

#include <bcid/imaging/image3.hpp>

#include <filesystem>

namespace bcid::imaging {

/// How voxel values are stored on write.
enum class PixelKind {
    Intensity,  ///< 32-bit float
    Label,      ///< 16-bit signed integer (values rounded; they must fit)
};

/// The image in `path` (its first component if it has several), converted to float, in the
/// world frame ITK gives every format (LPS; NIfTI's RAS qform/sform converted by ITK) in metres.
/// Throws bcid::Error naming the file: missing, unknown extension, unreadable, empty, more
/// than 2^31 voxels, non-finite geometry.
Image3 read_image(const std::filesystem::path& path);

/// Writes `image` to `path` (format by extension, millimetres on disk), through a temporary
/// name in the same folder that is renamed when complete. Throws bcid::Error naming the file.
void write_image(const std::filesystem::path& path, const Image3& image, PixelKind kind);

/// Whether `path`'s extension is an image format read_image reads (.nii, .nii.gz, .nrrd,
/// .nhdr, .mha, .mhd).
bool is_image_path(const std::filesystem::path& path);

}  // namespace bcid::imaging
