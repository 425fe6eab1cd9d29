// Private helper of mesh I/O: text tables of points (.xyz, .csv), with or without normals.
#pragma once

#include <bcid/core/types.hpp>

#include <filesystem>
#include <vector>

namespace bcid::mesh::io::detail {

/// Points of a text table, as written (no unit conversion, normals not normalised).
struct PointTable {
    MatX3 positions;           ///< (#P x 3)
    MatX3 normals;             ///< (#P x 3), or 0 rows for a table of three columns
    std::vector<Index> lines;  ///< (#P) 1-based line of each point in the file, for messages
};

/// Reads one point per line, "x y z" or "x y z nx ny nz" (every line the same), separated by
/// spaces, tabs, commas or semicolons (a run of them is one separator); '#' starts a comment,
/// blank lines are skipped, and the first line may be a header of names (no field a number).
/// Throws bcid::Error naming the file and the line for a field that is not a finite number or
/// a line with another number of fields; an empty table is not an error here.
PointTable read_point_table(const std::filesystem::path& path);

}  // namespace bcid::mesh::io::detail
