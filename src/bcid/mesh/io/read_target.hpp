// Reading registration targets as they come: triangle surfaces (closed or not, repaired later
// by mesh::repair_surface) and point clouds (.xyz, .csv, or vertex-only .ply .vtp .vtk).
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/core/units.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace bcid::mesh::io {

/// Fewer points than this in a point cloud is refused: too few to estimate normals or to
/// constrain a registration.
inline constexpr Index kMinimumTargetPoints = 10;

/// A target as read: a surface (faces) or a point cloud (no faces), with the file's normals.
struct TargetInput {
    MatX3 positions;  ///< (#V x 3, m) every point of the file, in file order
    MatX3i faces;     ///< (#F x 3) triangles as stored (any orientation); 0 rows: a point cloud
    MatX3 normals;    ///< (#V x 3) the file's point normals made unit, or 0 rows if it has none
    /// Zero normals found in the file: when there are any, all of the file's normals are
    /// dropped (`normals` has 0 rows, to be estimated) and the caller may warn.
    Index zero_normals = 0;
    /// Columns of a point table that its header named and that are neither coordinates nor
    /// normals (colours, intensity): left out, for the caller to say so.
    std::vector<std::string> ignored_columns;

    /// True when the file holds points only.
    [[nodiscard]] bool is_point_cloud() const { return faces.rows() == 0; }
};

/// Reads a target, scaling coordinates from `unit` to metres. Surfaces (.stl .obj .ply .vtp
/// .vtk) are read through VTK as read_surface does (polygons triangulated, STL corners merged),
/// but soups, open, non-manifold or inconsistently oriented surfaces are accepted as they are.
/// A file without polygons is a point cloud: .xyz or .csv tables (x y z [nx ny nz] per line,
/// see detail::read_point_table), or .ply .vtp .vtk with points only. Point normals come from
/// VTK's normals attribute (or a 3-component point array named Normals), PLY's nx ny nz, or
/// the table's last three columns; OBJ normals indexed per face corner are not kept. Throws
/// bcid::Error naming the file (and the line or point) for a missing, empty or malformed file,
/// an unknown extension, a non-finite coordinate or normal, or a point cloud of fewer than
/// kMinimumTargetPoints points.
TargetInput read_target(const std::filesystem::path& path, LengthUnit unit = LengthUnit::Metre);

/// A target given in memory (the Python API) checked as a file's would be: finite coordinates,
/// normals as many as the points, finite and made unit, all dropped when some are zero (counted
/// in zero_normals); throws bcid::Error naming `source` otherwise.
void check_given_target(TargetInput& target, const std::string& source);

}  // namespace bcid::mesh::io
