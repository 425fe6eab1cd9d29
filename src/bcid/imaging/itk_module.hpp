// C interface of the module libbcid_itk.so: ITK's NIfTI, NRRD and MetaImage readers and writers,
// which bcid loads on the first image it reads or writes.
//
// ITK's image I/O is 14 shared libraries, about a fifth of the tool's start-up, and only the
// image commands need it, so only this module links it. The interface is plain C (as the Gmsh
// module's): no C++ object or exception crosses the dlopen boundary. The module only moves
// voxels and geometry in and out of ITK; every check and message of bcid stays in image_io.cpp.
#pragma once

#include <cstddef>

namespace bcid::imaging::detail {
/// Version of this interface; the loader refuses a module that reports another one.
inline constexpr int kItkModuleAbi = 1;
}  // namespace bcid::imaging::detail

// The module builds with hidden visibility; only these functions are its interface.
#define BCID_ITK_API [[gnu::visibility("default")]]

extern "C" {

/// What went wrong in the module.
enum BcidItkError {
    BCID_ITK_OK = 0,
    BCID_ITK_NO_READER = 1,     ///< no NIfTI, NRRD or MetaImage reader takes the file
    BCID_ITK_EXCEPTION = 2,     ///< ITK threw: `message` holds its description
    BCID_ITK_OUT_OF_MEMORY = 3  ///< an allocation failed
};

/// An image as ITK reads it (millimetres, ITK's LPS world frame), or what went wrong.
struct BcidItkImage {
    int error;                     ///< a BcidItkError
    const char* message;           ///< ITK's description when error is BCID_ITK_EXCEPTION, else ""
    unsigned dims;                 ///< dimensions in the file (2 or 3 for bcid; others reported)
    std::size_t file_size[3];      ///< voxels per axis as the header declares them (first 3 axes)
    std::size_t components;        ///< components per voxel in the file
    std::size_t component_bytes;   ///< bytes per component in the file
    std::size_t size[3];           ///< voxels per axis of the float image read (bcid_itk_read only)
    double spacing_mm[3];          ///< (bcid_itk_read only)
    double origin_mm[3];           ///< (bcid_itk_read only)
    double direction[9];           ///< row after row (bcid_itk_read only)
    const float* values;           ///< x fastest, then y, then z; null for a header
    void* owner;                   ///< the module's storage; freed by bcid_itk_free_image
};

/// kItkModuleAbi of the module.
BCID_ITK_API int bcid_itk_abi(void);

/// The header of the image file `path` (dims, file_size, components, component_bytes); never
/// null, free it with bcid_itk_free_image.
BCID_ITK_API const BcidItkImage* bcid_itk_read_header(const char* path);

/// The image file `path` as float voxels (its first component) with its geometry; never null,
/// free it with bcid_itk_free_image.
BCID_ITK_API const BcidItkImage* bcid_itk_read(const char* path);

/// Frees the result of bcid_itk_read_header or bcid_itk_read (null is allowed).
BCID_ITK_API void bcid_itk_free_image(const BcidItkImage* image);

/// Writes `values` (x fastest) with the given geometry to `path`, compressed, as 32-bit floats
/// or, if `labels` != 0, as 16-bit signed integers (each value rounded; the caller checked that
/// they fit). Returns null on success, else ITK's description (free with bcid_itk_free_error).
BCID_ITK_API const char* bcid_itk_write(const char* path, const std::size_t size[3],
                                        const double spacing_mm[3], const double origin_mm[3],
                                        const double direction[9], const float* values,
                                        int labels);

/// Frees a message of bcid_itk_write (null is allowed).
BCID_ITK_API void bcid_itk_free_error(const char* message);
}
