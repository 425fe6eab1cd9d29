// Reading polygonal files through VTK's readers, with polygons and strips triangulated.
#include "vtk_poly_reader.hpp"

#include "file_access.hpp"
#include "input_guard.hpp"
#include "xml_vtk_check.hpp"
#include "legacy_vtk_check.hpp"
#include "surface_file_check.hpp"
#include "vtk_geometry_loader.hpp"
#include "vtk_convert.hpp"

#include <bcid/core/error.hpp>

#include <vtkAlgorithm.h>
#include <vtkCellArray.h>
#include <vtkCellType.h>
#include <vtkCellTypes.h>
#include <vtkPLYReader.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataReader.h>
#include <vtkTriangleFilter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>

namespace bcid::mesh::io::detail {

namespace fs = std::filesystem;

namespace {

// Runs `reader` and triangulates its polygons and strips; vertices and lines are dropped, the
// points (and their order) are kept as the reader gave them.
// The vertices, surface cells and their point data of an unstructured grid (a .vtu surface or
// point cloud) as poly data; lines are dropped as for poly data, volume and other cells refused.
vtkSmartPointer<vtkPolyData> grid_as_poly_data(vtkUnstructuredGrid* grid, const std::string& source) {
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    if (grid == nullptr || grid->GetNumberOfPoints() == 0) return poly;
    const vtkIdType nv = grid->GetNumberOfPoints();
    const vtkIdType nc = grid->GetNumberOfCells();
    check_cell_array(grid->GetCells(), nv, source, "cells");
    const vtkUnsignedCharArray* types = grid->GetCellTypesArray();
    if (nc > 0 && (types == nullptr || types->GetNumberOfValues() != nc))
        fail("{}: {} cell types for {} cells", source, types ? types->GetNumberOfValues() : 0, nc);
    auto verts = vtkSmartPointer<vtkCellArray>::New();
    auto polys = vtkSmartPointer<vtkCellArray>::New();
    auto strips = vtkSmartPointer<vtkCellArray>::New();
    for (vtkIdType c = 0; c < nc; ++c) {
        const int type = grid->GetCellType(c);
        vtkCellArray* into = nullptr;
        if (type == VTK_VERTEX || type == VTK_POLY_VERTEX) into = verts;
        else if (type == VTK_TRIANGLE || type == VTK_QUAD || type == VTK_POLYGON) into = polys;
        else if (type == VTK_TRIANGLE_STRIP) into = strips;
        else if (type != VTK_LINE && type != VTK_POLY_LINE)
            fail(
                "{}: cell {} is a {} (VTK type {}); a target is a surface of triangles, quads or "
                "polygons, or a point cloud of vertex cells (the boundary of a tet mesh: bcid "
                "simulate writes surface.vtu)",
                source, c, vtkCellTypes::GetClassNameFromTypeId(type), type);
        if (into == nullptr) continue;
        vtkIdType npts = 0;
        const vtkIdType* pts = nullptr;
        grid->GetCellPoints(c, npts, pts);
        into->InsertNextCell(npts, pts);
    }
    poly->SetPoints(grid->GetPoints());
    poly->GetPointData()->ShallowCopy(grid->GetPointData());
    poly->SetVerts(verts);
    poly->SetPolys(polys);
    poly->SetStrips(strips);
    return poly;
}

vtkSmartPointer<vtkPolyData> read_and_triangulate(vtkAlgorithm* reader, const std::string& source) {
    VtkErrorCapture capture;
    capture.watch(reader);
    reader->Update();
    capture.throw_if_failed(reader, source, "cannot read the surface file");
    vtkSmartPointer<vtkPolyData> input = vtkPolyData::SafeDownCast(reader->GetOutputDataObject(0));
    if (auto* grid = vtkUnstructuredGrid::SafeDownCast(reader->GetOutputDataObject(0)))
        input = grid_as_poly_data(grid, source);
    if (input == nullptr || input->GetNumberOfPoints() == 0)
        fail("{}: the file holds no points (not a surface file, or empty)", source);
    // The triangle filter follows the cell lists without bounds; a reader does not check them.
    const vtkIdType nv = input->GetNumberOfPoints();
    check_cell_array(input->GetVerts(), nv, source, "vertices");
    check_cell_array(input->GetLines(), nv, source, "lines");
    check_cell_array(input->GetPolys(), nv, source, "polygons");
    check_cell_array(input->GetStrips(), nv, source, "triangle strips");
    auto triangulate = vtkSmartPointer<vtkTriangleFilter>::New();
    capture.watch(triangulate);
    triangulate->SetInputData(input);
    triangulate->PassVertsOff();
    triangulate->PassLinesOff();
    triangulate->Update();
    capture.throw_if_failed(triangulate, source, "cannot triangulate the surface");
    // vtkTriangleFilter passes the input points through unchanged, unused ones included.
    return triangulate->GetOutput();
}

template <typename Reader>
vtkSmartPointer<Reader> make_reader(const std::string& source) {
    auto reader = vtkSmartPointer<Reader>::New();
    reader->SetFileName(source.c_str());
    return reader;
}

}  // namespace

bool is_poly_data_extension(const std::string& lower_extension) {
    return lower_extension == ".stl" || lower_extension == ".obj" || lower_extension == ".ply" ||
           lower_extension == ".vtp" || lower_extension == ".vtu" || lower_extension == ".vtk";
}

vtkSmartPointer<vtkPolyData> read_poly_data(const fs::path& path) {
    const std::string ext = lower_extension(path);
    const std::string source = path.string();
    vtkSmartPointer<vtkAlgorithm> reader;
    if (ext == ".stl") {  // VTK's STL and OBJ readers come from the module (merging corners)
        reader.TakeReference(vtk_geometry_module(source, "read STL").stl_reader(source.c_str()));
    } else if (ext == ".obj") {
        reader.TakeReference(vtk_geometry_module(source, "read OBJ").obj_reader(source.c_str()));
    } else if (ext == ".ply") {
        reader = make_reader<vtkPLYReader>(source);
    } else if (ext == ".vtp") {
        reader = make_reader<vtkXMLPolyDataReader>(source);
    } else if (ext == ".vtu") {
        reader = make_reader<vtkXMLUnstructuredGridReader>(source);
    } else if (ext == ".vtk") {
        reader = make_reader<vtkPolyDataReader>(source);
    } else {
        fail("{}: unknown surface extension '{}' (supported: .stl, .obj, .ply, .vtp, .vtu, .vtk)",
             source, ext);
    }
    check_input_file(path);
    if (ext == ".vtk") check_legacy_vtk(path, LegacyDataset::PolyData);
    if (ext == ".vtp" || ext == ".vtu") check_xml_counts(path);
    if (ext == ".ply") check_ply_header(path);
    if (ext == ".stl") check_stl(path);
    if (ext == ".obj") check_obj(path);
    return guard_library_call(source, "cannot read the surface file",
                              [&] { return read_and_triangulate(reader, source); });
}

MatX3i poly_triangles(vtkPolyData* poly, const std::string& source) {
    const vtkIdType nv = poly->GetNumberOfPoints();
    vtkCellArray* polys = poly->GetPolys();
    MatX3i faces(polys->GetNumberOfCells(), 3);
    Index f = 0;
    vtkIdType npts = 0;
    const vtkIdType* pts = nullptr;
    for (polys->InitTraversal(); polys->GetNextCell(npts, pts); ++f) {
        if (npts != 3) fail("{}: polygon {} has {} vertices after triangulation", source, f, npts);
        for (int a = 0; a < 3; ++a) {
            if (pts[a] < 0 || pts[a] >= nv)
                fail("{}: triangle {} refers to vertex {}, outside 0..{}", source, f, pts[a],
                     nv - 1);
            faces(f, a) = static_cast<int>(pts[a]);
        }
    }
    return faces;
}

bool obj_corners_split(vtkPolyData* poly, const std::string& lower_extension) {
    vtkPointData* data = poly->GetPointData();
    return lower_extension == ".obj" &&
           (data->GetNormals() != nullptr || data->GetTCoords() != nullptr);
}

}  // namespace bcid::mesh::io::detail
