// Reading tet meshes: .msh through the Gmsh SDK, .vtk and .vtu through VTK's readers.
#include <bcid/mesh/io/read_mesh.hpp>

#include "file_access.hpp"
#include "gmsh_session.hpp"
#include "input_guard.hpp"
#include "xml_vtk_check.hpp"
#include "legacy_vtk_check.hpp"
#include "vtk_convert.hpp"

#include <bcid/core/error.hpp>

#include <vtkCell.h>
#include <vtkCellType.h>
#include <vtkCellTypes.h>
#include <vtkGenericCell.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <cmath>
#include <memory>
#include <string>

namespace bcid::mesh::io {

namespace fs = std::filesystem;

namespace {

// Topological dimension of a VTK cell type, or -1 for a type VTK does not know.
int cell_dimension(int type) {
    const std::unique_ptr<vtkCell, void (*)(vtkCell*)> cell(vtkGenericCell::InstantiateCell(type),
                                                            [](vtkCell* c) {
                                                                if (c) c->Delete();
                                                            });
    return cell ? cell->GetCellDimension() : -1;
}

TetMesh from_unstructured_grid(vtkUnstructuredGrid* grid, double scale, const std::string& source) {
    if (grid == nullptr || grid->GetNumberOfPoints() == 0)
        fail("{}: the file holds no points (not an unstructured grid, or empty)", source);
    TetMesh mesh;
    mesh.rest_positions = detail::from_vtk_points(grid->GetPoints(), scale, source);
    const vtkIdType nv = grid->GetNumberOfPoints();
    const vtkIdType nc = grid->GetNumberOfCells();
    detail::check_cell_array(grid->GetCells(), nv, source, "cells");
    const vtkUnsignedCharArray* types = grid->GetCellTypesArray();
    if (nc > 0 && (types == nullptr || types->GetNumberOfValues() != nc))
        fail("{}: {} cell types for {} cells", source, types ? types->GetNumberOfValues() : 0, nc);
    Index num_tets = 0;
    for (vtkIdType c = 0; c < nc; ++c) {
        const int type = grid->GetCellType(c);
        if (type == VTK_TETRA) {
            ++num_tets;
            continue;
        }
        const int dim = cell_dimension(type);
        if (dim == 3 || dim < 0)
            fail(
                "{}: wrong cell type: cell {} is a {} (VTK type {}); only linear tetrahedra are "
                "supported",
                source, c, dim < 0 ? "unknown cell" : vtkCellTypes::GetClassNameFromTypeId(type),
                type);
    }
    mesh.tets.resize(num_tets, 4);
    Index t = 0;
    for (vtkIdType c = 0; c < nc; ++c) {
        if (grid->GetCellType(c) != VTK_TETRA) continue;
        vtkIdType npts = 0;
        const vtkIdType* pts = nullptr;
        grid->GetCellPoints(c, npts, pts);
        if (npts != 4) fail("{}: tetrahedron (cell {}) has {} nodes, not 4", source, c, npts);
        for (int a = 0; a < 4; ++a) {
            if (pts[a] < 0 || pts[a] >= nv)
                fail("{}: cell {} refers to node {}, outside 0..{}", source, c, pts[a], nv - 1);
            mesh.tets(t, a) = static_cast<int>(pts[a]);
        }
        ++t;
    }
    return mesh;
}

template <typename Reader>
TetMesh read_vtk_grid(const fs::path& path, double scale) {
    const std::string source = path.string();
    return detail::guard_library_call(source, "cannot read the VTK file", [&] {
        detail::VtkErrorCapture capture;
        auto reader = vtkSmartPointer<Reader>::New();
        capture.watch(reader);
        reader->SetFileName(source.c_str());
        reader->Update();
        capture.throw_if_failed(reader, source, "cannot read the VTK file");
        return from_unstructured_grid(reader->GetOutput(), scale, source);
    });
}

}  // namespace

TetMesh read_mesh(const fs::path& path, LengthUnit unit) {
    const std::string ext = detail::lower_extension(path);
    if (ext != ".msh" && ext != ".vtk" && ext != ".vtu")
        fail("{}: unknown volume mesh extension '{}' (supported: .msh, .vtk, .vtu)", path.string(),
             ext);
    detail::check_input_file(path);
    const double scale = metres_per(unit);
    TetMesh mesh;
    if (ext == ".msh") {
        mesh = detail::read_msh(path, scale);
    } else if (ext == ".vtk") {
        detail::check_legacy_vtk(path, detail::LegacyDataset::UnstructuredGrid);
        mesh = read_vtk_grid<vtkUnstructuredGridReader>(path, scale);
    } else {
        detail::check_xml_counts(path);
        mesh = read_vtk_grid<vtkXMLUnstructuredGridReader>(path, scale);
    }
    if (mesh.num_tets() == 0)
        fail("{}: the file holds no tetrahedra ({} nodes)", path.string(), mesh.num_nodes());
    return mesh;
}

}  // namespace bcid::mesh::io
