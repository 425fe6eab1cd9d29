// Writing triangle surfaces (.stl, .vtp, .ply, .obj) and point clouds (.vtp).
#pragma once

#include <bcid/mesh/io/data_array.hpp>
#include <bcid/mesh/surface_mesh.hpp>

#include <filesystem>

namespace bcid::mesh::io {

/// Writes a surface (m) to .stl (binary), .vtp (with point and cell arrays), .ply or .obj,
/// chosen by the extension; written to a temporary name and renamed.
void write_surface(const std::filesystem::path& path, const SurfaceMesh& surface,
                   const MeshArrays& arrays = {});

/// Writes points (#P x 3, m) as vertices of a .vtp poly data with named point arrays.
void write_point_cloud(const std::filesystem::path& path, const MatX3& points,
                       const std::vector<DataArray>& point_arrays);

}  // namespace bcid::mesh::io
