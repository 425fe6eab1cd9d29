// Finding and loading the Gmsh module with dlopen, so that Gmsh's ~90 libraries load only when a
// .msh file is read or written.
#include "gmsh_loader.hpp"

#include "module_loader.hpp"

#include <bcid/config.hpp>

namespace bcid::mesh::io::detail {

namespace fs = std::filesystem;

namespace {

constexpr ModuleSpec kGmsh{config::kGmshModuleFile, "BCID_GMSH_MODULE", "Gmsh", "bcid_gmsh_abi",
                           kGmshModuleAbi};

}  // namespace

std::vector<fs::path> gmsh_module_candidates() { return module_candidates(kGmsh); }

GmshModule load_gmsh_module() {
    // Never closed: Gmsh and OpenCASCADE keep process-wide state until exit.
    const OpenedModule opened = open_module(kGmsh);
    GmshModule module;
    module.path = opened.path;
    module.read = module_symbol<decltype(bcid_gmsh_read)>(kGmsh, opened, "bcid_gmsh_read");
    module.free_mesh =
        module_symbol<decltype(bcid_gmsh_free_mesh)>(kGmsh, opened, "bcid_gmsh_free_mesh");
    module.write = module_symbol<decltype(bcid_gmsh_write)>(kGmsh, opened, "bcid_gmsh_write");
    module.free_error =
        module_symbol<decltype(bcid_gmsh_free_error)>(kGmsh, opened, "bcid_gmsh_free_error");
    return module;
}

const GmshModule& gmsh_module() {
    // The loaded module is process-wide by nature. A function-local static initialises once and
    // thread-safely; a failed load throws, leaves it uninitialised and is retried by the next call.
    static const GmshModule module = load_gmsh_module();
    return module;
}

}  // namespace bcid::mesh::io::detail
