// C interface of the module libbcid_vtk_geometry.so: VTK's STL and OBJ readers and writers,
// which bcid loads on first STL or OBJ use.
//
// VTK's IOGeometry library pulls rendering, image I/O and their codecs (about 20 more shared
// libraries, a quarter of the tool's start-up), so only this module links it. It hands out new
// VTK objects configured as bcid reads and writes them; the caller owns them (one reference) and
// drives them through their base classes, which live in the VTK libraries both sides share.
#pragma once

class vtkAlgorithm;
class vtkWriter;

namespace bcid::mesh::io::detail {
/// Version of this interface; the loader refuses a module that reports another one.
inline constexpr int kVtkGeometryModuleAbi = 1;
}  // namespace bcid::mesh::io::detail

// The module builds with hidden visibility; only these functions are its interface.
#define BCID_VTK_GEOMETRY_API [[gnu::visibility("default")]]

extern "C" {

/// kVtkGeometryModuleAbi of the module.
BCID_VTK_GEOMETRY_API int bcid_vtk_geometry_abi(void);

/// A new vtkSTLReader of `path` that merges coincident corners (STL stores each triangle's
/// corners separately).
BCID_VTK_GEOMETRY_API vtkAlgorithm* bcid_vtk_geometry_stl_reader(const char* path);

/// A new vtkOBJReader of `path`.
BCID_VTK_GEOMETRY_API vtkAlgorithm* bcid_vtk_geometry_obj_reader(const char* path);

/// A new vtkSTLWriter that writes binary STL to `path`.
BCID_VTK_GEOMETRY_API vtkWriter* bcid_vtk_geometry_stl_writer(const char* path);

/// A new vtkOBJWriter of `path`.
BCID_VTK_GEOMETRY_API vtkWriter* bcid_vtk_geometry_obj_writer(const char* path);
}
