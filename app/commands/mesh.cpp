// bcid mesh beam: the structured beam of the paper (or any size).
#include "commands/commands.hpp"
#include "commands/common.hpp"

#include <bcid/core/error.hpp>
#include <bcid/core/units.hpp>
#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/mesh/io/write_mesh.hpp>

#include <iostream>

namespace bcid::app {

int run_mesh_beam(const BeamOptions& options) {
    try {
        const double unit = metres_per(parse_length_unit(options.length_unit));
        const mesh::TetMesh m = mesh::make_beam(
            options.nodes, Vec3(options.size[0], options.size[1], options.size[2]) * unit);
        mesh::io::MshWriteOptions msh;
        msh.version = options.msh_version;
        msh.binary = options.binary;
        mesh::io::write_mesh(options.output, m, {}, msh);
        std::cerr << "wrote " << options.output << ": " << m.num_nodes() << " nodes, " << m.num_tets()
                  << " tetrahedra\n";
        return kExitOk;
    } catch (const std::exception& e) {
        return exit_after_error(e);
    }
}

}  // namespace bcid::app
