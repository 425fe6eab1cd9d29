// Writing tet meshes: .vtu and legacy .vtk through VTK's writers, .msh through the Gmsh SDK.
#include <bcid/mesh/io/write_mesh.hpp>

#include "file_access.hpp"
#include "gmsh_session.hpp"
#include "vtk_convert.hpp"

#include <bcid/core/atomic_file.hpp>
#include <bcid/core/error.hpp>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <string>

namespace bcid::mesh::io {

namespace fs = std::filesystem;

namespace {

vtkSmartPointer<vtkUnstructuredGrid> to_unstructured_grid(const MatX3& positions,
                                                          const MatX4i& tets,
                                                          const MeshArrays& arrays,
                                                          const std::string& source) {
    const Index nv = positions.rows();
    auto cells = vtkSmartPointer<vtkCellArray>::New();
    cells->AllocateExact(tets.rows(), tets.size());
    for (Index t = 0; t < tets.rows(); ++t) {
        vtkIdType ids[4];
        for (int a = 0; a < 4; ++a) {
            if (tets(t, a) < 0 || tets(t, a) >= nv)
                fail("{}: tet {} refers to node {}, outside 0..{}", source, t, tets(t, a), nv - 1);
            ids[a] = tets(t, a);
        }
        cells->InsertNextCell(4, ids);
    }
    auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
    grid->SetPoints(detail::to_vtk_points(positions));
    grid->SetCells(VTK_TETRA, cells);
    detail::add_arrays(grid->GetPointData(), arrays.point_arrays, nv, "point", source);
    detail::add_arrays(grid->GetCellData(), arrays.cell_arrays, tets.rows(), "cell", source);
    return grid;
}

template <typename Writer>
void write_vtk_grid(Writer* writer, vtkUnstructuredGrid* grid, const fs::path& temporary,
                    const std::string& source) {
    detail::VtkErrorCapture capture;
    capture.watch(writer);
    const std::string name = temporary.string();
    writer->SetFileName(name.c_str());
    writer->SetInputData(grid);
    const int ok = writer->Write();
    capture.throw_if_failed(writer, source, "cannot write the VTK file");
    if (ok != 1) fail("{}: cannot write the VTK file (the writer reported failure)", source);
}

}  // namespace

void write_mesh(const fs::path& path, const MatX3& positions, const MatX4i& tets,
                const MeshArrays& arrays, const MshWriteOptions& msh) {
    const std::string ext = detail::lower_extension(path);
    const std::string source = path.string();
    if (ext != ".vtu" && ext != ".vtk" && ext != ".msh")
        fail("{}: unknown volume mesh extension '{}' (supported: .vtu, .vtk, .msh)", source, ext);
    if (ext == ".msh") {
        write_atomically(path, [&](const fs::path& temporary) {
            detail::write_msh(path, temporary, positions, tets, msh);
        });
        return;
    }
    const vtkSmartPointer<vtkUnstructuredGrid> grid =
        to_unstructured_grid(positions, tets, arrays, source);
    write_atomically(path, [&](const fs::path& temporary) {
        if (ext == ".vtu") {
            auto writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
            writer->SetDataModeToAppended();
            writer->EncodeAppendedDataOff();  // raw binary, not base64
            writer->SetHeaderTypeToUInt64();  // meshio 5.0 misreads raw data with UInt32 headers
            write_vtk_grid(writer.Get(), grid, temporary, source);
        } else {
            auto writer = vtkSmartPointer<vtkUnstructuredGridWriter>::New();
            writer->SetFileTypeToBinary();  // the ASCII form keeps 11 significant digits
            // Version 4.2, not VTK 9's default 5.1, which older VTK and meshio cannot read.
            writer->SetFileVersion(vtkDataWriter::VTK_LEGACY_READER_VERSION_4_2);
            write_vtk_grid(writer.Get(), grid, temporary, source);
        }
    });
}

void write_mesh(const fs::path& path, const TetMesh& mesh, const MeshArrays& arrays,
                const MshWriteOptions& msh) {
    write_mesh(path, mesh.rest_positions, mesh.tets, arrays, msh);
}

}  // namespace bcid::mesh::io
