// Reading tetrahedral volume meshes: Gmsh .msh (Gmsh SDK), legacy .vtk and .vtu (VTK).
#pragma once

#include <bcid/core/units.hpp>
#include <bcid/mesh/tet_mesh.hpp>

#include <filesystem>

namespace bcid::mesh::io {

/// Reads a tet mesh from .msh (versions 1, 2.2, 4.1; ASCII or binary), .vtk or .vtu, scaling
/// coordinates from `unit` to metres. All nodes are kept (.msh: in tag order, numbered from 0;
/// Gmsh's MSH 1/2 reader drops nodes that no element uses), tets in file order. Lower-dimensional
/// cells are ignored; other 3D cells, a missing, truncated or malformed file, a non-finite
/// coordinate, a bad node index or a file without tets throw bcid::Error naming the file.
TetMesh read_mesh(const std::filesystem::path& path, LengthUnit unit = LengthUnit::Metre);

}  // namespace bcid::mesh::io
