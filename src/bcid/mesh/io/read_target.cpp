// Reading targets: VTK polygonal files (surfaces or vertex-only clouds) and text point tables.
#include <bcid/mesh/io/read_target.hpp>

#include "file_access.hpp"
#include "point_table.hpp"
#include "vtk_convert.hpp"
#include "vtk_poly_reader.hpp"

#include <bcid/core/error.hpp>
#include <bcid/mesh/merge_vertices.hpp>

#include <vtkDataArray.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>

#include <cmath>
#include <string>
#include <vector>

namespace bcid::mesh::io {

namespace fs = std::filesystem;

namespace {

// Normals shorter than this are zero (unit-less: files store unit or near-unit normals).
constexpr double kZeroNormal = 1e-12;

// The file's point normals: VTK's normals attribute, else a 3-component array named Normals.
vtkDataArray* point_normals(vtkPolyData* poly) {
    vtkPointData* data = poly->GetPointData();
    if (vtkDataArray* normals = data->GetNormals()) return normals;
    for (const char* name : {"Normals", "normals", "Normal", "normal"})
        if (vtkDataArray* array = data->GetArray(name);
            array != nullptr && array->GetNumberOfComponents() == 3)
            return array;
    return nullptr;
}

MatX3 to_matrix(vtkDataArray* array) {
    MatX3 values(array->GetNumberOfTuples(), 3);
    for (Index i = 0; i < values.rows(); ++i)
        for (int k = 0; k < 3; ++k) values(i, k) = array->GetComponent(i, k);
    return values;
}

// Makes the normals unit; throws for a non-finite one (`where(i)` names point i); drops all of
// them when some are zero, counting those in `target.zero_normals`.
template <typename Where>
void normalise_normals(TargetInput& target, const std::string& source, const Where& where) {
    for (Index i = 0; i < target.normals.rows(); ++i) {
        if (!target.normals.row(i).allFinite())
            fail("{}: {} has a non-finite normal ({}, {}, {})", source, where(i),
                 target.normals(i, 0), target.normals(i, 1), target.normals(i, 2));
        const double length = target.normals.row(i).norm();
        if (length <= kZeroNormal)
            ++target.zero_normals;
        else
            target.normals.row(i) /= length;
    }
    if (target.zero_normals > 0) target.normals.resize(0, 3);
}

TargetInput read_table(const fs::path& path, LengthUnit unit) {
    detail::PointTable table = detail::read_point_table(path);
    TargetInput target;
    target.positions = table.positions * metres_per(unit);
    target.normals = std::move(table.normals);
    target.ignored_columns = std::move(table.ignored_columns);
    target.faces.resize(0, 3);
    normalise_normals(target, path.string(), [&table](Index i) {
        return fmt::format("line {}", table.lines[static_cast<size_t>(i)]);
    });
    return target;
}

TargetInput read_vtk(const fs::path& path, LengthUnit unit) {
    const std::string source = path.string();
    const vtkSmartPointer<vtkPolyData> poly = detail::read_poly_data(path);
    TargetInput target;
    target.positions = detail::from_vtk_points(poly->GetPoints(), metres_per(unit), source);
    target.faces = detail::poly_triangles(poly, source);
    target.normals.resize(0, 3);
    const std::string ext = detail::lower_extension(path);
    if (detail::obj_corners_split(poly, ext)) {
        // Normals per face corner: merged corners would have several.
        SurfaceMesh merged = merge_coincident_vertices({target.positions, target.faces}, 0.0);
        target.positions = std::move(merged.positions);
        target.faces = std::move(merged.faces);
    } else if (vtkDataArray* normals = point_normals(poly)) {
        target.normals = to_matrix(normals);
        normalise_normals(target, source, [](Index i) { return fmt::format("point {}", i); });
    }
    return target;
}

}  // namespace

TargetInput read_target(const fs::path& path, LengthUnit unit) {
    const std::string ext = detail::lower_extension(path);
    const std::string source = path.string();
    const bool table = ext == ".xyz" || ext == ".csv";
    if (!table && !detail::is_poly_data_extension(ext))
        fail(
            "{}: unknown target extension '{}' (supported: surfaces .stl, .obj, .ply, .vtp, .vtu, "
            ".vtk; point clouds .xyz, .csv, .ply, .vtp, .vtu, .vtk)",
            source, ext);
    TargetInput target = table ? read_table(path, unit) : read_vtk(path, unit);
    if (target.positions.rows() == 0) fail("{}: the file holds no points", source);
    if (target.is_point_cloud() && target.positions.rows() < kMinimumTargetPoints)
        fail("{}: a point cloud of {} points, at least {} are needed", source,
             target.positions.rows(), kMinimumTargetPoints);
    return target;
}

void check_given_target(TargetInput& target, const std::string& source) {
    if (!target.positions.allFinite()) fail("{}: the target has a non-finite coordinate", source);
    if (target.normals.rows() != 0 && target.normals.rows() != target.positions.rows())
        fail("{}: {} normals for {} points (give one per point, or none)", source, target.normals.rows(),
             target.positions.rows());
    normalise_normals(target, source, [](Index i) { return fmt::format("point {}", i); });
}

}  // namespace bcid::mesh::io
