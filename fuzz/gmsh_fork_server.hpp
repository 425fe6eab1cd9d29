// The mesh_msh target's fork server (gmsh_fork_server.cpp).
#pragma once

#include <filesystem>

namespace bcid::fuzz {

/// Loads the Gmsh module, reads `warm_up` (a valid .msh) once in this process, then forks a small
/// server process from which every .msh read of this process starts its reader
/// (mesh::io::detail::set_reader_runner). A reader forked from the fuzzing process copies its
/// address space, AddressSanitizer's shadow and allocator included, at about 15 ms an input on
/// this VM; forked from the server, which holds little, it costs a fraction of that. The server
/// starts them with the product's own run_reader_process, and what they send is decoded by the
/// product's read_msh_in_child: only the process they are forked from differs.
void start_gmsh_fork_server(const std::filesystem::path& warm_up);

}  // namespace bcid::fuzz
