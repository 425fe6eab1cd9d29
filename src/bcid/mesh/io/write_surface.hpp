// Writing triangle surfaces (.stl, .vtp, .ply, .obj) and point clouds (.vtp).
#pragma once

#include <bcid/mesh/io/data_array.hpp>
#include <bcid/mesh/surface_mesh.hpp>

#include <filesystem>

namespace bcid::mesh::io {

/// Writes a surface (m) to .stl (binary, float32), .vtp (Float64, with the point and cell arrays),
/// .ply (binary, float32) or .obj, chosen by the extension; only .vtp keeps arrays. Written to a
/// temporary name and renamed; errors (bad array length, directory) name `path`.
void write_surface(const std::filesystem::path& path, const SurfaceMesh& surface,
                   const MeshArrays& arrays = {});

/// Writes points (#P x 3, m) as a .vtp poly data with one vertex cell per point and named point
/// arrays (#P rows each).
void write_point_cloud(const std::filesystem::path& path, const MatX3& points,
                       const std::vector<DataArray>& point_arrays);

}  // namespace bcid::mesh::io
