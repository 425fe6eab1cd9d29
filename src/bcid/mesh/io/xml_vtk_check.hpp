// Private helper of mesh I/O: checking a VTK XML file (.vtu, .vtp) before VTK's reader trusts it.
#pragma once

#include <filesystem>

namespace bcid::mesh::io::detail {

/// Throws bcid::Error naming the VTK XML file at `path` if a NumberOfPoints, NumberOfCells
/// (Verts, Lines, Strips, Polys), NumberOfTuples or NumberOfComponents attribute is not a
/// count or exceeds the limits of bcid/core/input_limits.hpp, if the declared points and cells
/// need more values than the file can hold (kMaxCompressionRatio times its size if compressed),
/// or if the header of a compressed data array (appended or inline) declares blocks that
/// uncompress to more than that: VTK allocates each block as its header says.
void check_xml_counts(const std::filesystem::path& path);

}  // namespace bcid::mesh::io::detail
