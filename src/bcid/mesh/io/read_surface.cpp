// Reading triangle surfaces through VTK's readers, with polygons and strips triangulated.
#include <bcid/mesh/io/read_surface.hpp>

#include "file_access.hpp"
#include "vtk_convert.hpp"
#include "vtk_poly_reader.hpp"

#include <bcid/core/error.hpp>
#include <bcid/mesh/merge_vertices.hpp>

#include <vtkPolyData.h>

#include <string>

namespace bcid::mesh::io {

SurfaceMesh read_surface(const std::filesystem::path& path, LengthUnit unit) {
    const std::string source = path.string();
    const vtkSmartPointer<vtkPolyData> poly = detail::read_poly_data(path);
    SurfaceMesh surface;
    surface.positions = detail::from_vtk_points(poly->GetPoints(), metres_per(unit), source);
    surface.faces = detail::poly_triangles(poly, source);
    if (surface.num_faces() == 0)
        fail("{}: the file holds no triangles or polygons ({} points)", source,
             surface.num_vertices());
    // vtkOBJReader gives every face corner its own point when a file indexes normals or
    // texture coordinates apart from vertices; merge exactly coincident points back.
    if (detail::obj_corners_split(poly, detail::lower_extension(path)))
        surface = merge_coincident_vertices(surface, 0.0);
    return surface;
}

}  // namespace bcid::mesh::io
