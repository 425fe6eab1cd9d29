// Private helpers: unstructured grids of one cell type, written as .vtu (tet meshes, surfaces and
// point clouds alike, so that every .vtu output opens in ParaView and in meshio).
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/mesh/io/data_array.hpp>

#include <vtkSmartPointer.h>

#include <filesystem>
#include <string>

class vtkUnstructuredGrid;

namespace bcid::mesh::io::detail {

/// A grid of `num_cells` cells of VTK type `cell_type`, each of `corners` point indices read
/// row by row from `cells` (row-major, #cells x corners), with the named arrays; throws
/// bcid::Error naming `source`, the `cell_name` and its index when an index is outside the points.
vtkSmartPointer<vtkUnstructuredGrid> make_grid(const MatX3& positions, int cell_type, int corners,
                                               const int* cells, Index num_cells,
                                               const MeshArrays& arrays, const std::string& source,
                                               const char* cell_name);

/// Writes `grid` to `path` as VTK XML (appended raw binary, UInt64 headers, which meshio 5.0
/// reads), through a temporary name in the same folder that is renamed when complete.
void write_vtu(const std::filesystem::path& path, vtkUnstructuredGrid* grid);

}  // namespace bcid::mesh::io::detail
