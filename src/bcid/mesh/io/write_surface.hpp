// Writing triangle surfaces (.stl, .vtu, .vtp, .ply, .obj) and point clouds (.vtu, .vtp).
#pragma once

#include <bcid/mesh/io/data_array.hpp>
#include <bcid/mesh/surface_mesh.hpp>

#include <filesystem>
#include <future>

namespace bcid::mesh::io {

/// Writes a surface (m) to .stl (binary, float32), .vtu (triangle cells; Float64, with the point
/// and cell arrays; meshio reads it), .vtp (likewise, as poly data), .ply (binary, float32) or
/// .obj, chosen by the extension; only .vtu and .vtp keep arrays. Written to a
/// temporary name and renamed; errors (bad array length, directory) name `path`.
void write_surface(const std::filesystem::path& path, const SurfaceMesh& surface,
                   const MeshArrays& arrays = {});

/// Starts loading the module that reads and writes .stl and .obj (libbcid_vtk_geometry.so) on a
/// thread of its own and returns at once; the future is ready once the module is loaded (or its
/// load has failed: the read or write that needs it then reports why). For a program that writes
/// such a file after other work, as `bcid simulate` writes surface.stl after its solve: the load
/// (about 16 ms on the benchmark VM) then overlaps the work. VTK is not to be used on other
/// threads until the future is ready (the module's libraries register VTK classes as they load).
std::future<void> load_stl_obj_module_async();

/// Writes points (#P x 3, m) with one vertex cell per point and named point arrays (#P rows
/// each): .vtu (an unstructured grid, which meshio reads) or .vtp (poly data).
void write_point_cloud(const std::filesystem::path& path, const MatX3& points,
                       const std::vector<DataArray>& point_arrays);

}  // namespace bcid::mesh::io
