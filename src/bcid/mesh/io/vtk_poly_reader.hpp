// Private helpers of mesh I/O: reading polygonal files (.stl .obj .ply .vtp .vtk) through VTK.
#pragma once

#include <bcid/core/types.hpp>

#include <vtkSmartPointer.h>

#include <filesystem>
#include <string>

class vtkPolyData;

namespace bcid::mesh::io::detail {

/// True for the extensions read_poly_data reads (".stl", ".obj", ".ply", ".vtp", ".vtk").
bool is_poly_data_extension(const std::string& lower_extension);

/// Reads `path` with VTK's reader for its extension and triangulates its polygons and strips;
/// vertices and lines are dropped, every point is kept in file order with its point data, STL
/// corners are merged (exactly coincident). Throws bcid::Error naming the file for an unknown
/// extension, a missing or unreadable file, a VTK error or a file without points.
vtkSmartPointer<vtkPolyData> read_poly_data(const std::filesystem::path& path);

/// (#F x 3) triangles of a triangulated `poly` (0 rows if it has none); throws bcid::Error
/// naming `source` for a cell that is not a triangle or an index out of range.
MatX3i poly_triangles(vtkPolyData* poly, const std::string& source);

/// True when `poly` came from an OBJ file whose normals or texture coordinates are indexed
/// apart from its vertices: vtkOBJReader then gave each face corner its own point.
bool obj_corners_split(vtkPolyData* poly, const std::string& lower_extension);

}  // namespace bcid::mesh::io::detail
