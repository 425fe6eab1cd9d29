// Loading the VTK geometry module libbcid_vtk_geometry.so (vtk_geometry_module.hpp) on first STL
// or OBJ use.
#pragma once

#include "vtk_geometry_module.hpp"

#include <filesystem>
#include <vector>

namespace bcid::mesh::io::detail {

/// Entry points of the loaded module and the file they come from.
struct VtkGeometryModule {
    std::filesystem::path path;
    decltype(&bcid_vtk_geometry_stl_reader) stl_reader = nullptr;
    decltype(&bcid_vtk_geometry_obj_reader) obj_reader = nullptr;
    decltype(&bcid_vtk_geometry_stl_writer) stl_writer = nullptr;
    decltype(&bcid_vtk_geometry_obj_writer) obj_writer = nullptr;
};

/// Paths where the module is looked for, in order (module_loader.hpp); $BCID_VTK_GEOMETRY_MODULE
/// alone when it is set and not empty.
std::vector<std::filesystem::path> vtk_geometry_module_candidates();

/// Loads the first candidate that exists (new on each call, never unloaded); throws bcid::Error
/// when none exists, it cannot be loaded, or it has another interface version.
VtkGeometryModule load_vtk_geometry_module();

/// The module, loaded by the first call that succeeds (thread-safe) and kept for the process;
/// throws bcid::Error naming `source` ("<source>: cannot read STL ...: ...") when it cannot be.
const VtkGeometryModule& vtk_geometry_module(const std::string& source, const char* action);

}  // namespace bcid::mesh::io::detail
