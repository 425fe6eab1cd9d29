// Finding and loading the Gmsh module libbcid_gmsh.so (gmsh_module.hpp) on first .msh use.
#pragma once

#include "gmsh_module.hpp"

#include <filesystem>
#include <vector>

namespace bcid::mesh::io::detail {

/// Entry points of a loaded Gmsh module and the file they come from.
struct GmshModule {
    std::filesystem::path path;
    decltype(&bcid_gmsh_read) read = nullptr;
    decltype(&bcid_gmsh_free_mesh) free_mesh = nullptr;
    decltype(&bcid_gmsh_write) write = nullptr;
    decltype(&bcid_gmsh_free_error) free_error = nullptr;
};

/// Paths where the module is looked for, in order: only $BCID_GMSH_MODULE when it is set and not
/// empty, else the build tree's lib/ and then the install directory (<libdir>/bcid).
std::vector<std::filesystem::path> gmsh_module_candidates();

/// Loads the first candidate that exists (new on each call, never unloaded); throws bcid::Error
/// when none exists, it cannot be loaded, or it has another interface version.
GmshModule load_gmsh_module();

/// The module, loaded by the first call that succeeds (thread-safe) and kept for the process.
const GmshModule& gmsh_module();

}  // namespace bcid::mesh::io::detail
