// Reading triangle surfaces: .stl (ASCII, binary), .obj, .ply, .vtp, legacy .vtk (VTK readers).
#pragma once

#include <bcid/core/units.hpp>
#include <bcid/mesh/surface_mesh.hpp>

#include <filesystem>

namespace bcid::mesh::io {

/// Reads a triangle surface, scaling coordinates from `unit` to metres. Polygons and strips are
/// triangulated, vertices and lines ignored, all points kept in file order, except: coincident
/// STL corners are merged, and so are OBJ vertices that VTK duplicated per face corner (files
/// with separate normal or texture indices; order is then first use). OBJ, STL and PLY are read
/// in single precision. A missing, malformed or triangle-free file throws bcid::Error naming it.
SurfaceMesh read_surface(const std::filesystem::path& path,
                         LengthUnit unit = LengthUnit::Metre);

}  // namespace bcid::mesh::io
