// The mesh_msh target's fork server (gmsh_fork_server.cpp).
#pragma once

#include <filesystem>

namespace bcid::fuzz {

/// Loads the Gmsh module, reads `warm_up` (a valid .msh) once in this process, then forks a small
/// server process that serves every .msh read of this process (mesh::io::detail::set_reader_runner).
/// A reader forked from the fuzzing process copies its address space, AddressSanitizer's shadow and
/// allocator included, at about 15 ms an input on this VM. The server forks a reader from itself
/// and keeps it for up to 500 inputs (a fresh one after a death): the reader runs the product's
/// prepare_reader_process and write_reader_result, and what it sends is decoded by the product's
/// read_msh_in_child. What differs from the product, which forks one reader per file: the process
/// a reader starts from, and that one reader reads several files (Gmsh initialised and finalised
/// around each by the product's session).
void start_gmsh_fork_server(const std::filesystem::path& warm_up);

}  // namespace bcid::fuzz
