// Writing triangle surfaces and point clouds through VTK's writers.
#include <bcid/mesh/io/write_surface.hpp>

#include "file_access.hpp"
#include "vtk_convert.hpp"

#include <bcid/core/atomic_file.hpp>
#include <bcid/core/error.hpp>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkOBJWriter.h>
#include <vtkPLYWriter.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSTLWriter.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataWriter.h>

#include <string>

namespace bcid::mesh::io {

namespace fs = std::filesystem;

namespace {

vtkSmartPointer<vtkPolyData> to_poly_data(const SurfaceMesh& surface, const MeshArrays& arrays,
                                          const std::string& source) {
    const Index nv = surface.num_vertices();
    auto polys = vtkSmartPointer<vtkCellArray>::New();
    polys->AllocateExact(surface.num_faces(), surface.faces.size());
    for (Index f = 0; f < surface.num_faces(); ++f) {
        vtkIdType ids[3];
        for (int a = 0; a < 3; ++a) {
            if (surface.faces(f, a) < 0 || surface.faces(f, a) >= nv)
                fail("{}: triangle {} refers to vertex {}, outside 0..{}", source, f,
                     surface.faces(f, a), nv - 1);
            ids[a] = surface.faces(f, a);
        }
        polys->InsertNextCell(3, ids);
    }
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    poly->SetPoints(detail::to_vtk_points(surface.positions));
    poly->SetPolys(polys);
    detail::add_arrays(poly->GetPointData(), arrays.point_arrays, nv, "point", source);
    detail::add_arrays(poly->GetCellData(), arrays.cell_arrays, surface.num_faces(), "cell",
                       source);
    return poly;
}

template <typename Writer>
void run_writer(Writer* writer, vtkPolyData* poly, const fs::path& temporary,
                const std::string& source) {
    detail::VtkErrorCapture capture;
    capture.watch(writer);
    const std::string name = temporary.string();
    writer->SetFileName(name.c_str());
    writer->SetInputData(poly);
    const int ok = writer->Write();
    capture.throw_if_failed(writer, source, "cannot write the surface file");
    if (ok != 1) fail("{}: cannot write the surface file (the writer reported failure)", source);
}

void write_vtp(const fs::path& path, vtkPolyData* poly) {
    write_atomically(path, [&](const fs::path& temporary) {
        auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
        writer->SetDataModeToAppended();
        writer->EncodeAppendedDataOff();  // raw binary, not base64
        writer->SetHeaderTypeToUInt64();  // meshio 5.0 misreads raw data with UInt32 headers
        run_writer(writer.Get(), poly, temporary, path.string());
    });
}

}  // namespace

void write_surface(const fs::path& path, const SurfaceMesh& surface, const MeshArrays& arrays) {
    const std::string ext = detail::lower_extension(path);
    const std::string source = path.string();
    if (ext != ".stl" && ext != ".vtp" && ext != ".ply" && ext != ".obj")
        fail("{}: unknown surface extension '{}' (supported: .stl, .vtp, .ply, .obj)", source, ext);
    const vtkSmartPointer<vtkPolyData> poly = to_poly_data(surface, arrays, source);
    if (ext == ".vtp") {
        write_vtp(path, poly);
        return;
    }
    write_atomically(path, [&](const fs::path& temporary) {
        if (ext == ".stl") {
            auto writer = vtkSmartPointer<vtkSTLWriter>::New();
            writer->SetFileTypeToBinary();
            run_writer(writer.Get(), poly, temporary, source);
        } else if (ext == ".ply") {
            auto writer = vtkSmartPointer<vtkPLYWriter>::New();
            writer->SetFileTypeToBinary();
            run_writer(writer.Get(), poly, temporary, source);
        } else {
            auto writer = vtkSmartPointer<vtkOBJWriter>::New();
            run_writer(writer.Get(), poly, temporary, source);
        }
    });
}

void write_point_cloud(const fs::path& path, const MatX3& points,
                       const std::vector<DataArray>& point_arrays) {
    const std::string source = path.string();
    if (detail::lower_extension(path) != ".vtp")
        fail("{}: unknown point cloud extension '{}' (supported: .vtp)", source,
             detail::lower_extension(path));
    auto verts = vtkSmartPointer<vtkCellArray>::New();
    verts->AllocateExact(points.rows(), points.rows());
    for (vtkIdType i = 0; i < points.rows(); ++i) verts->InsertNextCell(1, &i);
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    poly->SetPoints(detail::to_vtk_points(points));
    poly->SetVerts(verts);
    detail::add_arrays(poly->GetPointData(), point_arrays, points.rows(), "point", source);
    write_vtp(path, poly);
}

}  // namespace bcid::mesh::io
