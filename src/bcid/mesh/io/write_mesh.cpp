// Writing tet meshes: .vtu and legacy .vtk through VTK's writers, .msh through the Gmsh SDK.
#include <bcid/mesh/io/write_mesh.hpp>

#include "file_access.hpp"
#include "gmsh_session.hpp"
#include "vtk_convert.hpp"
#include "vtu_grid.hpp"

#include <bcid/core/atomic_file.hpp>
#include <bcid/core/error.hpp>

#include <vtkCellType.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridWriter.h>

#include <string>

namespace bcid::mesh::io {

namespace fs = std::filesystem;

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
    const vtkSmartPointer<vtkUnstructuredGrid> grid = detail::make_grid(
        positions, VTK_TETRA, 4, tets.data(), tets.rows(), arrays, source, "tet");
    if (ext == ".vtu") {
        detail::write_vtu(path, grid);
        return;
    }
    write_atomically(path, [&](const fs::path& temporary) {
        auto writer = vtkSmartPointer<vtkUnstructuredGridWriter>::New();
        writer->SetFileTypeToBinary();  // the ASCII form keeps 11 significant digits
        // Version 4.2, not VTK 9's default 5.1, which older VTK and meshio cannot read.
        writer->SetFileVersion(vtkDataWriter::VTK_LEGACY_READER_VERSION_4_2);
        detail::run_writer(writer.Get(), grid.Get(), temporary.string(), source, "VTK file");
    });
}

void write_mesh(const fs::path& path, const TetMesh& mesh, const MeshArrays& arrays,
                const MshWriteOptions& msh) {
    write_mesh(path, mesh.rest_positions, mesh.tets, arrays, msh);
}

}  // namespace bcid::mesh::io
