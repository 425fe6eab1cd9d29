// Private helper of mesh I/O: checking a legacy .vtk file before VTK's reader trusts it.
#pragma once

#include <filesystem>

namespace bcid::mesh::io::detail {

/// The dataset a legacy .vtk reader expects.
enum class LegacyDataset { UnstructuredGrid, PolyData };

/// Walks the whole legacy .vtk file at `path` (ASCII or binary, file versions 2 to 5.1) the way
/// VTK's reader will and throws bcid::Error naming the file for anything VTK would trust and
/// crash on: a bad header, another dataset than `expected`, a count past the limits of
/// bcid/core/input_limits.hpp or larger than the file can hold, a cell list whose sizes or
/// offsets do not add up, a node index outside the points, a cell type VTK cannot build, a
/// CELL_TYPES count that is not the cell count, an unknown section or data type.
void check_legacy_vtk(const std::filesystem::path& path, LegacyDataset expected);

}  // namespace bcid::mesh::io::detail
