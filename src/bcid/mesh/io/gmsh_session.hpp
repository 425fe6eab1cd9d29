// Private helpers of mesh I/O over the Gmsh SDK (through its module): reading and writing .msh.
#pragma once

#include <bcid/mesh/io/write_mesh.hpp>
#include <bcid/mesh/tet_mesh.hpp>

#include <filesystem>

namespace bcid::mesh::io::detail {

/// All nodes of a .msh file in tag order (coordinates times `scale`) and its linear tets in
/// element tag order; throws bcid::Error naming `path` on any Gmsh error, a 3D cell that is not
/// a linear tet, or when bcid was built without Gmsh or cannot load its Gmsh module.
TetMesh read_msh(const std::filesystem::path& path, double scale);

/// Writes (#V x 3) positions and (#T x 4) tets to `temporary` as .msh (`options`); errors name
/// `path`. Nodes used by no tet are kept through one-node point elements in MSH 1 and 2.2.
void write_msh(const std::filesystem::path& path, const std::filesystem::path& temporary,
               const MatX3& positions, const MatX4i& tets, const MshWriteOptions& options);

}  // namespace bcid::mesh::io::detail
