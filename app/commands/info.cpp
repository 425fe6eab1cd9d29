// bcid info: mesh statistics as text or JSON.
#include "commands/commands.hpp"
#include "commands/common.hpp"

#include <bcid/core/error.hpp>
#include <bcid/core/units.hpp>
#include <bcid/mesh/io/read_mesh.hpp>
#include <bcid/mesh/mesh_quality.hpp>

#include <fmt/format.h>

#include <iostream>

namespace bcid::app {

int run_info(const InfoOptions& options) {
    try {
        const mesh::TetMesh m = mesh::io::read_mesh(options.mesh, parse_length_unit(options.length_unit));
        const mesh::MeshQuality q = mesh::mesh_quality(m);
        if (options.json) {
            nlohmann::json j;
            j["file"] = options.mesh;
            j["nodes"] = q.nodes;
            j["elements"] = q.elements;
            j["bounding_box_m"] = {{"min", {q.bbox_min.x(), q.bbox_min.y(), q.bbox_min.z()}},
                                   {"max", {q.bbox_max.x(), q.bbox_max.y(), q.bbox_max.z()}}};
            j["volume_m3"] = q.volume;
            j["surface_area_m2"] = q.surface_area;
            j["boundary_faces"] = q.boundary_faces;
            j["min_dihedral_deg"] = q.min_dihedral_deg;
            j["max_dihedral_deg"] = q.max_dihedral_deg;
            j["inverted_elements"] = q.inverted;
            j["degenerate_elements"] = q.degenerate;
            std::cout << j.dump(2) << "\n";
        } else {
            const Vec3 extent = q.bbox_max - q.bbox_min;
            std::cout << fmt::format(
                "file              {}\n"
                "nodes             {}\n"
                "elements          {} tetrahedra\n"
                "bounding box      [{:.6g}, {:.6g}, {:.6g}] - [{:.6g}, {:.6g}, {:.6g}] m\n"
                "extent            {:.6g} x {:.6g} x {:.6g} m\n"
                "volume            {:.6g} m^3\n"
                "surface area      {:.6g} m^2 ({} boundary triangles)\n"
                "dihedral angles   {:.2f} to {:.2f} degrees\n"
                "inverted          {}\n"
                "degenerate        {}\n",
                options.mesh, q.nodes, q.elements, q.bbox_min.x(), q.bbox_min.y(), q.bbox_min.z(),
                q.bbox_max.x(), q.bbox_max.y(), q.bbox_max.z(), extent.x(), extent.y(), extent.z(),
                q.volume, q.surface_area, q.boundary_faces, q.min_dihedral_deg, q.max_dihedral_deg,
                q.inverted, q.degenerate);
        }
        return kExitOk;
    } catch (const std::exception& e) {
        return exit_after_error(e);
    }
}

}  // namespace bcid::app
