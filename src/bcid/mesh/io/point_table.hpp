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
    /// Columns a header named that are neither coordinates nor normals (colours, intensity),
    /// left out; empty without a header.
    std::vector<std::string> ignored_columns;
};

/// Reads one point per line, "x y z" or "x y z nx ny nz" (every line the same), separated by
/// spaces, tabs, commas or semicolons (a run of them is one separator); '#' starts a comment,
/// blank lines are skipped, and the first line may be a header of names (no field a number).
/// A header that names x, y and z (any case, leading '/' as CloudCompare writes "//X" dropped)
/// says which columns they are, and nx ny nz (or normal_x normal_y normal_z) which columns are
/// the normals, in any order among other columns, which are left out (ignored_columns; a header
/// that begins with a separator, as pandas writes ",x,y,z" for its index, has an unnamed first
/// column, "(unnamed)"; so has a header that begins with a tab, pandas' "\tx\ty\tz", when the
/// data have one column more than it names). Without
/// such a header, six columns are x y z nx ny nz (of any length, made unit by the caller),
/// unless columns 4 to 6 are never negative and not all of unit length: colours (x y z r g b),
/// refused rather than taken for normals. Throws bcid::Error naming the file and the line for a
/// field that is not a finite number, a line with another number of fields, or such colours;
/// an empty table is not an error here.
PointTable read_point_table(const std::filesystem::path& path);

}  // namespace bcid::mesh::io::detail
