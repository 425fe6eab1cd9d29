// Writing triangle surfaces and point clouds through VTK's writers.
#include <bcid/mesh/io/write_surface.hpp>

#include "file_access.hpp"
#include "vtk_geometry_loader.hpp"
#include "vtk_convert.hpp"
#include "vtu_grid.hpp"

#include <bcid/core/atomic_file.hpp>
#include <bcid/core/error.hpp>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkWriter.h>
#include <vtkPLYWriter.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataWriter.h>

#include <numeric>
#include <string>
#include <system_error>
#include <vector>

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

void write_vtp(const fs::path& path, vtkPolyData* poly) {
    write_atomically(path, [&](const fs::path& temporary) {
        auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
        writer->SetDataModeToAppended();
        writer->EncodeAppendedDataOff();  // raw binary, not base64
        writer->SetHeaderTypeToUInt64();  // meshio 5.0 misreads raw data with UInt32 headers
        writer->SetCompressionLevel(1);  // zlib's fastest: 6-7 % of `bcid simulate` at VTK's default 5
        detail::run_writer(writer.Get(), poly, temporary.string(), path.string(), "surface file");
    });
}

}  // namespace

std::future<void> load_stl_obj_module_async() {
    try {
        return std::async(std::launch::async, [] {
            try {
                detail::vtk_geometry_module("the STL and OBJ module", "load it");
            } catch (const Error&) {
                // Reported by the read or write that needs it.
            }
        });
    } catch (const std::system_error&) {  // no thread to be had: it loads on first use
        std::promise<void> ready;
        ready.set_value();
        return ready.get_future();
    }
}

void write_surface(const fs::path& path, const SurfaceMesh& surface, const MeshArrays& arrays) {
    const std::string ext = detail::lower_extension(path);
    const std::string source = path.string();
    if (ext != ".stl" && ext != ".vtu" && ext != ".vtp" && ext != ".ply" && ext != ".obj")
        fail("{}: unknown surface extension '{}' (supported: .stl, .vtu, .vtp, .ply, .obj)", source,
             ext);
    if (ext == ".vtu") {
        detail::write_vtu(path, detail::make_grid(surface.positions, VTK_TRIANGLE, 3,
                                                  surface.faces.data(), surface.num_faces(), arrays,
                                                  source, "triangle"));
        return;
    }
    const vtkSmartPointer<vtkPolyData> poly = to_poly_data(surface, arrays, source);
    if (ext == ".vtp") {
        write_vtp(path, poly);
        return;
    }
    // VTK's STL and OBJ writers come from the module, loaded before any file is made.
    decltype(&bcid_vtk_geometry_stl_writer) geometry_writer = nullptr;
    if (ext == ".stl") geometry_writer = detail::vtk_geometry_module(source, "write STL").stl_writer;
    if (ext == ".obj") geometry_writer = detail::vtk_geometry_module(source, "write OBJ").obj_writer;
    write_atomically(path, [&](const fs::path& temporary) {
        if (geometry_writer != nullptr) {
            vtkSmartPointer<vtkWriter> writer;
            writer.TakeReference(geometry_writer(temporary.c_str()));
            writer->SetInputData(poly);
            detail::run_vtk_write(writer, [&writer] { return writer->Write(); }, source,
                                  "surface file");
        } else {
            auto writer = vtkSmartPointer<vtkPLYWriter>::New();
            writer->SetFileTypeToBinary();
            detail::run_writer(writer.Get(), poly.Get(), temporary.string(), source, "surface file");
        }
    });
}

void write_point_cloud(const fs::path& path, const MatX3& points,
                       const std::vector<DataArray>& point_arrays) {
    const std::string source = path.string();
    const std::string ext = detail::lower_extension(path);
    if (ext != ".vtu" && ext != ".vtp")
        fail("{}: unknown point cloud extension '{}' (supported: .vtu, .vtp)", source, ext);
    std::vector<int> ids(static_cast<std::size_t>(points.rows()));
    std::iota(ids.begin(), ids.end(), 0);
    if (ext == ".vtu") {
        detail::write_vtu(path, detail::make_grid(points, VTK_VERTEX, 1, ids.data(), points.rows(),
                                                  {point_arrays, {}}, source, "vertex"));
        return;
    }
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
