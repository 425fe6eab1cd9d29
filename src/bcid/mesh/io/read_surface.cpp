// Reading triangle surfaces through VTK's readers, with polygons and strips triangulated.
#include <bcid/mesh/io/read_surface.hpp>

#include "file_access.hpp"
#include "vtk_convert.hpp"

#include <bcid/core/error.hpp>

#include <vtkAlgorithm.h>
#include <vtkCellArray.h>
#include <vtkOBJReader.h>
#include <vtkPLYReader.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataReader.h>
#include <vtkSTLReader.h>
#include <vtkSmartPointer.h>
#include <vtkTriangleFilter.h>
#include <vtkXMLPolyDataReader.h>

#include <array>
#include <map>
#include <string>
#include <vector>

namespace bcid::mesh::io {

namespace fs = std::filesystem;

namespace {

// Runs `reader` and triangulates its polygons and strips; vertices and lines are dropped, the
// points (and their order) are kept as the reader gave them.
vtkSmartPointer<vtkPolyData> read_and_triangulate(vtkAlgorithm* reader, const std::string& source) {
    detail::VtkErrorCapture capture;
    capture.watch(reader);
    reader->Update();
    capture.throw_if_failed(reader, source, "cannot read the surface file");
    vtkPolyData* input = vtkPolyData::SafeDownCast(reader->GetOutputDataObject(0));
    if (input == nullptr || input->GetNumberOfPoints() == 0)
        fail("{}: the file holds no points (not a surface file, or empty)", source);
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

SurfaceMesh to_surface(vtkPolyData* poly, double scale, const std::string& source) {
    SurfaceMesh surface;
    surface.positions = detail::from_vtk_points(poly->GetPoints(), scale, source);
    const vtkIdType nv = poly->GetNumberOfPoints();
    vtkCellArray* polys = poly->GetPolys();
    surface.faces.resize(polys->GetNumberOfCells(), 3);
    Index f = 0;
    vtkIdType npts = 0;
    const vtkIdType* pts = nullptr;
    for (polys->InitTraversal(); polys->GetNextCell(npts, pts); ++f) {
        if (npts != 3) fail("{}: polygon {} has {} vertices after triangulation", source, f, npts);
        for (int a = 0; a < 3; ++a) {
            if (pts[a] < 0 || pts[a] >= nv)
                fail("{}: triangle {} refers to vertex {}, outside 0..{}", source, f, pts[a],
                     nv - 1);
            surface.faces(f, a) = static_cast<int>(pts[a]);
        }
    }
    if (surface.num_faces() == 0)
        fail("{}: the file holds no triangles or polygons ({} points)", source,
             surface.num_vertices());
    return surface;
}

// vtkOBJReader gives every face corner its own point when a file indexes normals or texture
// coordinates apart from vertices; merge exactly coincident points back (first one kept).
void merge_coincident_vertices(SurfaceMesh& surface) {
    std::map<std::array<double, 3>, int> first;
    std::vector<int> remap(static_cast<size_t>(surface.num_vertices()));
    std::vector<Index> kept;
    for (Index i = 0; i < surface.num_vertices(); ++i) {
        const std::array<double, 3> key{surface.positions(i, 0), surface.positions(i, 1),
                                        surface.positions(i, 2)};
        const auto [it, inserted] = first.emplace(key, static_cast<int>(kept.size()));
        if (inserted) kept.push_back(i);
        remap[static_cast<size_t>(i)] = it->second;
    }
    if (static_cast<Index>(kept.size()) == surface.num_vertices()) return;
    MatX3 positions(static_cast<Index>(kept.size()), 3);
    for (size_t k = 0; k < kept.size(); ++k)
        positions.row(static_cast<Index>(k)) = surface.positions.row(kept[k]);
    surface.positions = std::move(positions);
    for (Index f = 0; f < surface.num_faces(); ++f)
        for (int a = 0; a < 3; ++a)
            surface.faces(f, a) = remap[static_cast<size_t>(surface.faces(f, a))];
}

template <typename Reader>
vtkSmartPointer<Reader> make_reader(const std::string& source) {
    auto reader = vtkSmartPointer<Reader>::New();
    reader->SetFileName(source.c_str());
    return reader;
}

}  // namespace

SurfaceMesh read_surface(const fs::path& path, LengthUnit unit) {
    const std::string ext = detail::lower_extension(path);
    const std::string source = path.string();
    vtkSmartPointer<vtkAlgorithm> reader;
    if (ext == ".stl") {
        auto stl = make_reader<vtkSTLReader>(source);
        stl->MergingOn();  // STL stores each triangle's corners separately
        reader = stl;
    } else if (ext == ".obj") {
        reader = make_reader<vtkOBJReader>(source);
    } else if (ext == ".ply") {
        reader = make_reader<vtkPLYReader>(source);
    } else if (ext == ".vtp") {
        reader = make_reader<vtkXMLPolyDataReader>(source);
    } else if (ext == ".vtk") {
        reader = make_reader<vtkPolyDataReader>(source);
    } else {
        fail("{}: unknown surface extension '{}' (supported: .stl, .obj, .ply, .vtp, .vtk)", source,
             ext);
    }
    detail::require_readable_file(path);
    const vtkSmartPointer<vtkPolyData> poly = read_and_triangulate(reader, source);
    SurfaceMesh surface = to_surface(poly, metres_per(unit), source);
    vtkPointData* data = poly->GetPointData();
    if (ext == ".obj" && (data->GetNormals() != nullptr || data->GetTCoords() != nullptr))
        merge_coincident_vertices(surface);
    return surface;
}

}  // namespace bcid::mesh::io
