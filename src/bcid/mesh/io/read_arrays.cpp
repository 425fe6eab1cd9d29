// Reading named point and cell arrays with VTK's unstructured grid readers.
#include <bcid/mesh/io/read_arrays.hpp>

#include "file_access.hpp"
#include "input_guard.hpp"
#include "vtk_convert.hpp"

#include <bcid/core/error.hpp>
#include <bcid/mesh/io/read_mesh.hpp>

#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkType.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace bcid::mesh::io {

namespace fs = std::filesystem;

namespace {

// Rows `rows` of a VTK data array as a (#rows x components) matrix.
DataArray convert(vtkDataArray* data, const std::vector<vtkIdType>& rows) {
    DataArray out;
    out.name = data->GetName() ? data->GetName() : "";
    const int type = data->GetDataType();
    out.integer = type != VTK_FLOAT && type != VTK_DOUBLE;
    const int nc = data->GetNumberOfComponents();
    out.values.resize(static_cast<Index>(rows.size()), nc);
    for (size_t r = 0; r < rows.size(); ++r)
        for (int k = 0; k < nc; ++k)
            out.values(static_cast<Index>(r), k) = data->GetComponent(rows[r], k);
    return out;
}

std::vector<DataArray> convert_all(vtkDataSetAttributes* attributes,
                                   const std::vector<vtkIdType>& rows, vtkIdType expected,
                                   const char* kind, const std::string& source) {
    std::vector<DataArray> out;
    for (int a = 0; a < attributes->GetNumberOfArrays(); ++a) {
        vtkDataArray* data = attributes->GetArray(a);  // null for string and other arrays
        if (data == nullptr || data->GetName() == nullptr) continue;
        if (data->GetNumberOfTuples() != expected)
            fail("{}: {} array '{}' has {} values, expected {} (one per {})", source, kind,
                 data->GetName(), data->GetNumberOfTuples(), expected, kind);
        out.push_back(convert(data, rows));
    }
    return out;
}

template <typename Reader>
void read_grid_arrays(MeshWithArrays& out) {
    detail::VtkErrorCapture capture;
    auto reader = vtkSmartPointer<Reader>::New();
    capture.watch(reader);
    reader->SetFileName(out.source.c_str());
    reader->Update();
    capture.throw_if_failed(reader, out.source, "cannot read the VTK file");
    vtkUnstructuredGrid* grid = reader->GetOutput();
    const vtkIdType nv = grid->GetNumberOfPoints();
    const vtkIdType nc = grid->GetNumberOfCells();
    if (nv != out.mesh.num_nodes())
        fail("{}: the file changed while it was read ({} points, then {})", out.source,
             out.mesh.num_nodes(), nv);
    std::vector<vtkIdType> points(static_cast<size_t>(nv));
    for (vtkIdType i = 0; i < nv; ++i) points[static_cast<size_t>(i)] = i;
    std::vector<vtkIdType> tets;
    for (vtkIdType c = 0; c < nc; ++c)
        if (grid->GetCellType(c) == VTK_TETRA) tets.push_back(c);
    out.arrays.point_arrays = convert_all(grid->GetPointData(), points, nv, "point", out.source);
    out.arrays.cell_arrays = convert_all(grid->GetCellData(), tets, nc, "cell", out.source);
}

template <typename Reader>
MeshWithArrays read_grid(const fs::path& path) {
    MeshWithArrays out;
    out.source = path.string();
    out.mesh = read_mesh(path);  // its checks and messages: cells, indices, coordinates
    detail::guard_library_call(out.source, "cannot read the VTK file",
                               [&] { read_grid_arrays<Reader>(out); });
    return out;
}

}  // namespace

MeshWithArrays read_arrays(const fs::path& path) {
    const std::string ext = detail::lower_extension(path);
    if (ext != ".vtu" && ext != ".vtk")
        fail("{}: unknown extension '{}' for a mesh with arrays (supported: .vtu, .vtk)",
             path.string(), ext);
    detail::require_readable_file(path);
    if (ext == ".vtk") return read_grid<vtkUnstructuredGridReader>(path);
    return read_grid<vtkXMLUnstructuredGridReader>(path);
}

bool has_point_array(const MeshWithArrays& data, const std::string& name) {
    const auto& arrays = data.arrays.point_arrays;
    return std::any_of(arrays.begin(), arrays.end(),
                       [&](const DataArray& a) { return a.name == name; });
}

const MatX& point_array(const MeshWithArrays& data, const std::string& name, Index components) {
    const auto& arrays = data.arrays.point_arrays;
    const auto it = std::find_if(arrays.begin(), arrays.end(),
                                 [&](const DataArray& a) { return a.name == name; });
    if (it == arrays.end()) {
        std::string names;
        for (const DataArray& a : arrays) names += (names.empty() ? "" : ", ") + a.name;
        fail("{}: missing point array '{}' (the file has: {})", data.source, name,
             names.empty() ? "no point arrays" : names);
    }
    if (it->values.cols() != components)
        fail("{}: point array '{}' has {} components, expected {}", data.source, name,
             it->values.cols(), components);
    for (Index i = 0; i < it->values.rows(); ++i)
        for (Index k = 0; k < components; ++k)
            if (!std::isfinite(it->values(i, k)))
                fail("{}: point array '{}' holds a non-finite value at node {} ({})", data.source,
                     name, i, it->values(i, k));
    return it->values;
}

}  // namespace bcid::mesh::io
