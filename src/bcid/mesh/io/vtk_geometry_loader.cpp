// Loading the VTK geometry module with dlopen, so that VTK's IOGeometry and what it pulls
// (rendering, image I/O, codecs) load only when an STL or OBJ file is read or written.
#include "vtk_geometry_loader.hpp"

#include "module_loader.hpp"

#include <bcid/config.hpp>

#include <string>

namespace bcid::mesh::io::detail {

namespace fs = std::filesystem;

namespace {

constexpr ModuleSpec kVtkGeometry{config::kVtkGeometryModuleFile, "BCID_VTK_GEOMETRY_MODULE",
                                  "STL and OBJ", "bcid_vtk_geometry_abi", kVtkGeometryModuleAbi};

}  // namespace

std::vector<fs::path> vtk_geometry_module_candidates() { return module_candidates(kVtkGeometry); }

VtkGeometryModule load_vtk_geometry_module() {
    const OpenedModule opened = open_module(kVtkGeometry);
    VtkGeometryModule module;
    module.path = opened.path;
    module.stl_reader = module_symbol<decltype(bcid_vtk_geometry_stl_reader)>(
        kVtkGeometry, opened, "bcid_vtk_geometry_stl_reader");
    module.obj_reader = module_symbol<decltype(bcid_vtk_geometry_obj_reader)>(
        kVtkGeometry, opened, "bcid_vtk_geometry_obj_reader");
    module.stl_writer = module_symbol<decltype(bcid_vtk_geometry_stl_writer)>(
        kVtkGeometry, opened, "bcid_vtk_geometry_stl_writer");
    module.obj_writer = module_symbol<decltype(bcid_vtk_geometry_obj_writer)>(
        kVtkGeometry, opened, "bcid_vtk_geometry_obj_writer");
    return module;
}

const VtkGeometryModule& vtk_geometry_module(const std::string& source, const char* action) {
    return module_once<&load_vtk_geometry_module>(source, action);
}

}  // namespace bcid::mesh::io::detail
