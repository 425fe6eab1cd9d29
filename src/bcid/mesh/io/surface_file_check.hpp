// Private helpers of mesh I/O: checking STL and OBJ files before VTK's readers trust them.
#pragma once

#include <filesystem>

namespace bcid::mesh::io::detail {

/// Throws bcid::Error naming the STL file at `path` if it is binary and its header declares more
/// triangles than its bytes hold (vtkSTLReader allocates them all first).
void check_stl(const std::filesystem::path& path);

/// Throws bcid::Error naming the OBJ file at `path` (and the line) if a face, line or point
/// refers to a vertex, texture coordinate or normal the file does not define, or by a zero or
/// relative (negative) index: vtkOBJReader follows them without a check.
void check_obj(const std::filesystem::path& path);

}  // namespace bcid::mesh::io::detail
