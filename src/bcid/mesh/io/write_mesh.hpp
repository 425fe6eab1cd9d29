// Writing tetrahedral meshes: .vtu (with named arrays), legacy .vtk, Gmsh .msh.
#pragma once

#include <bcid/mesh/io/data_array.hpp>
#include <bcid/mesh/tet_mesh.hpp>

#include <filesystem>

namespace bcid::mesh::io {

/// Options of the .msh writer.
struct MshWriteOptions {
    double version = 4.1;  ///< 1, 2.2 or 4.1
    bool binary = false;   ///< MSH 1 has no binary form: version 1 with binary throws
};

/// Writes (#V x 3, m) positions and tets with point and cell arrays (rows = #V or #T) to .vtu
/// (raw appended binary, zlib, Float64 / Int32) or legacy .vtk (binary, version 4.2), chosen by
/// the extension; .msh writes the geometry only (all nodes kept). The file is written to a
/// temporary name and renamed, so a failure leaves no partial file; errors name `path`.
void write_mesh(const std::filesystem::path& path, const MatX3& positions, const MatX4i& tets,
                const MeshArrays& arrays = {}, const MshWriteOptions& msh = {});

/// Writes a TetMesh at its rest positions (see the overload above).
void write_mesh(const std::filesystem::path& path, const TetMesh& mesh,
                const MeshArrays& arrays = {}, const MshWriteOptions& msh = {});

}  // namespace bcid::mesh::io
