// Unstructured grids of one cell type and their .vtu writer.
#include "vtu_grid.hpp"

#include "vtk_convert.hpp"

#include <bcid/core/atomic_file.hpp>
#include <bcid/core/error.hpp>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <vector>

namespace bcid::mesh::io::detail {

vtkSmartPointer<vtkUnstructuredGrid> make_grid(const MatX3& positions, int cell_type, int corners,
                                               const int* cells, Index num_cells,
                                               const MeshArrays& arrays, const std::string& source,
                                               const char* cell_name) {
    const Index nv = positions.rows();
    auto array = vtkSmartPointer<vtkCellArray>::New();
    array->AllocateExact(num_cells, num_cells * corners);
    std::vector<vtkIdType> ids(static_cast<std::size_t>(corners));
    for (Index c = 0; c < num_cells; ++c) {
        for (int a = 0; a < corners; ++a) {
            const int v = cells[c * corners + a];
            if (v < 0 || v >= nv)
                fail("{}: {} {} refers to node {}, outside 0..{}", source, cell_name, c, v, nv - 1);
            ids[static_cast<std::size_t>(a)] = v;
        }
        array->InsertNextCell(corners, ids.data());
    }
    auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
    grid->SetPoints(to_vtk_points(positions));
    grid->SetCells(cell_type, array);
    add_arrays(grid->GetPointData(), arrays.point_arrays, nv, "point", source);
    add_arrays(grid->GetCellData(), arrays.cell_arrays, num_cells, "cell", source);
    return grid;
}

void write_vtu(const std::filesystem::path& path, vtkUnstructuredGrid* grid) {
    const std::string source = path.string();
    write_atomically(path, [&](const std::filesystem::path& temporary) {
        auto writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
        writer->SetDataModeToAppended();
        writer->EncodeAppendedDataOff();  // raw binary, not base64
        writer->SetHeaderTypeToUInt64();  // meshio 5.0 misreads raw data with UInt32 headers
        writer->SetCompressionLevel(1);  // zlib's fastest: 6-7 % of `bcid simulate` at VTK's default 5
        run_writer(writer.Get(), grid, temporary.string(), source, "VTK file");
    });
}

}  // namespace bcid::mesh::io::detail
