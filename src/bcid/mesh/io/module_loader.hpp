// Finding and loading bcid's own dlopen modules (the Gmsh module, the VTK geometry module): each
// links libraries that only some commands need, so that the others do not load them at start-up.
#pragma once

#include <bcid/core/error.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace bcid::mesh::io::detail {

/// What names one module: its file, the environment variable that overrides where it is looked
/// for, and the words its messages use ("Gmsh" gives "bcid was built with Gmsh support but the
/// module ... was not found" and "the Gmsh module ... has no function ...").
struct ModuleSpec {
    const char* file = "";         ///< e.g. libbcid_gmsh.so
    const char* env = "";          ///< e.g. BCID_GMSH_MODULE
    const char* support = "";      ///< e.g. "Gmsh"
    const char* abi_symbol = "";   ///< the module's `int f(void)` that returns its interface version
    int abi = 0;                   ///< the interface version this bcid needs
};

/// A module opened with dlopen (never closed: the libraries it links keep process-wide state).
struct OpenedModule {
    std::filesystem::path path;
    void* handle = nullptr;
};

/// Paths where the module is looked for, in order: only $env when it is set and not empty, else
/// beside the binary that holds bcid's code (installed and build-tree layouts) and then the
/// install directory (<libdir>/bcid).
std::vector<std::filesystem::path> module_candidates(const ModuleSpec& spec);

/// Opens the first candidate that exists and checks its interface version; throws bcid::Error
/// when none exists, it cannot be loaded, or it has another version.
OpenedModule open_module(const ModuleSpec& spec);

/// The address of the function `name` of an opened module; throws bcid::Error when it is missing.
void* module_function(const ModuleSpec& spec, const OpenedModule& module, const char* name);

/// The function `name` of an opened module as a pointer of the interface function's type.
template <typename Function>
Function* module_symbol(const ModuleSpec& spec, const OpenedModule& module, const char* name) {
    return reinterpret_cast<Function*>(module_function(spec, module, name));  // NOLINT: dlsym
}

/// What `Load` (a module's loader) returns, loaded by the first call that succeeds (thread-safe:
/// a function-local static; a failed load throws, leaves it uninitialised and is retried by the
/// next call) and kept for the process. Throws bcid::Error "<source>: cannot <action>: <why>".
template <auto Load>
const auto& module_once(const std::string& source, const char* action) {
    try {
        static const auto module = Load();
        return module;
    } catch (const Error& e) {
        fail("{}: cannot {}: {}", source, action, e.what());
    }
}

}  // namespace bcid::mesh::io::detail
