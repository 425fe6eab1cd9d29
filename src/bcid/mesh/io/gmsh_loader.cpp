// Finding and loading the Gmsh module with dlopen, so that Gmsh's ~90 libraries load only when a
// .msh file is read or written.
#include "gmsh_loader.hpp"

#include <bcid/config.hpp>
#include <bcid/core/error.hpp>

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <system_error>

namespace bcid::mesh::io::detail {

namespace fs = std::filesystem;

namespace {

std::string dl_error() {
    const char* message = dlerror();
    return message != nullptr ? message : "unknown dlopen error";
}

// The symbol `name` of `handle`, cast to the type of the interface function `Function`.
template <typename Function>
Function* symbol(void* handle, const fs::path& path, const char* name) {
    dlerror();  // clear a stale error
    void* address = dlsym(handle, name);
    if (address == nullptr)
        fail("the Gmsh module {} has no function {}: {}", path.string(), name, dl_error());
    return reinterpret_cast<Function*>(address);  // NOLINT: dlsym returns functions as void*
}

}  // namespace

namespace {

// The file that holds this code: a shared library (libbcid.so, a Python extension) by dladdr, or
// the executable that linked the static library (/proc/self/exe: dladdr names the main program
// as it was invoked, which may be a bare name).
fs::path binary_holding_bcid() {
    Dl_info info{};
    std::error_code ec;
    if (dladdr(reinterpret_cast<void*>(&gmsh_module_candidates), &info) != 0 &&  // NOLINT
        info.dli_fname != nullptr) {
        const fs::path path(info.dli_fname);
        const std::string name = path.filename().string();
        if (name.find(".so") != std::string::npos) {
            fs::path canonical = fs::canonical(path, ec);
            if (!ec) return canonical;
        }
    }
    fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    return ec ? fs::path() : exe;
}

}  // namespace

std::vector<fs::path> gmsh_module_candidates() {
    const char* env = std::getenv("BCID_GMSH_MODULE");
    if (env != nullptr && *env != '\0') return {fs::path(env)};
    std::vector<fs::path> out;
    const auto add = [&out](const fs::path& dir) {
        const fs::path path = (dir / config::kGmshModuleFile).lexically_normal();
        if (std::find(out.begin(), out.end(), path) == out.end()) out.push_back(path);
    };
    const fs::path binary = binary_holding_bcid();
    if (!binary.empty()) {
        const fs::path dir = binary.parent_path();
        add(dir / config::kGmshModuleDirFromBin);  // an installed executable: bin/ -> lib/bcid/
        add(dir / "bcid");                         // an installed libbcid.so: lib/ -> lib/bcid/
        add(dir / "lib" / "bcid");                 // the build tree's tools (build/bcid)
        add(dir / ".." / "lib" / "bcid");          // the build tree's tests, fuzzers, benchmarks
        add(dir / config::kGmshModuleDirFromPython);  // the installed Python package
        add(dir / ".." / ".." / "lib" / "bcid");   // the build tree's Python package (python/bcid/)
    }
    add(fs::path(config::kGmshModuleInstallDir));  // a program elsewhere that links libbcid.a
    return out;
}

GmshModule load_gmsh_module() {
    const std::vector<fs::path> candidates = gmsh_module_candidates();
    std::string looked_in;
    for (const fs::path& path : candidates) {
        std::error_code ec;
        if (!fs::is_regular_file(path, ec)) {
            looked_in += (looked_in.empty() ? "" : ", ") + path.string();
            continue;
        }
        // Never closed: Gmsh and OpenCASCADE keep process-wide state until exit.
        void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (handle == nullptr)
            fail("bcid was built with Gmsh support but the module {} cannot be loaded: {}",
                 path.string(), dl_error());
        const int abi = symbol<decltype(bcid_gmsh_abi)>(handle, path, "bcid_gmsh_abi")();
        if (abi != kGmshModuleAbi)
            fail("the Gmsh module {} has interface version {}, this bcid needs {}", path.string(),
                 abi, kGmshModuleAbi);
        GmshModule module;
        module.path = path;
        module.read = symbol<decltype(bcid_gmsh_read)>(handle, path, "bcid_gmsh_read");
        module.free_mesh =
            symbol<decltype(bcid_gmsh_free_mesh)>(handle, path, "bcid_gmsh_free_mesh");
        module.write = symbol<decltype(bcid_gmsh_write)>(handle, path, "bcid_gmsh_write");
        module.free_error =
            symbol<decltype(bcid_gmsh_free_error)>(handle, path, "bcid_gmsh_free_error");
        return module;
    }
    fail(
        "bcid was built with Gmsh support but the module {} was not found (looked in {}); set "
        "BCID_GMSH_MODULE to its path",
        config::kGmshModuleFile, looked_in);
}

const GmshModule& gmsh_module() {
    // The loaded module is process-wide by nature. A function-local static initialises once and
    // thread-safely; a failed load throws, leaves it uninitialised and is retried by the next call.
    static const GmshModule module = load_gmsh_module();
    return module;
}

}  // namespace bcid::mesh::io::detail
