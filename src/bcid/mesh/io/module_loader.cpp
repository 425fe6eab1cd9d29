// Finding and loading bcid's dlopen modules, relative to the binary that holds bcid's code.
#include "module_loader.hpp"

#include <bcid/config.hpp>

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <system_error>

namespace bcid::mesh::io::detail {

namespace fs = std::filesystem;

namespace {

std::string dl_error() {
    const char* message = dlerror();
    return message != nullptr ? message : "unknown dlopen error";
}

// The file that holds this code: a shared library (libbcid.so, a Python extension) by dladdr, or
// the executable that linked the static library (/proc/self/exe: dladdr names the main program
// as it was invoked, which may be a bare name).
fs::path binary_holding_bcid() {
    Dl_info info{};
    std::error_code ec;
    if (dladdr(reinterpret_cast<void*>(&module_candidates), &info) != 0 &&  // NOLINT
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

std::vector<fs::path> module_candidates(const ModuleSpec& spec) {
    const char* env = std::getenv(spec.env);
    if (env != nullptr && *env != '\0') return {fs::path(env)};
    std::vector<fs::path> out;
    const auto add = [&out, &spec](const fs::path& dir) {
        const fs::path path = (dir / spec.file).lexically_normal();
        if (std::find(out.begin(), out.end(), path) == out.end()) out.push_back(path);
    };
    const fs::path binary = binary_holding_bcid();
    if (!binary.empty()) {
        const fs::path dir = binary.parent_path();
        add(dir / config::kModuleDirFromBin);     // an installed executable: bin/ -> lib/bcid/
        add(dir / "bcid");                        // an installed libbcid.so: lib/ -> lib/bcid/
        add(dir / "lib" / "bcid");                // the build tree's tools (build/bcid)
        add(dir / ".." / "lib" / "bcid");         // the build tree's tests, fuzzers, benchmarks
        add(dir / config::kModuleDirFromPython);  // the installed Python package
        add(dir / ".." / ".." / "lib" / "bcid");  // the build tree's Python package (python/bcid/)
    }
    add(fs::path(config::kModuleInstallDir));  // a program elsewhere that links libbcid.a
    return out;
}

void* module_function(const ModuleSpec& spec, const OpenedModule& module, const char* name) {
    dlerror();  // clear a stale error
    void* address = dlsym(module.handle, name);
    if (address == nullptr)
        fail("the {} module {} has no function {}: {}", spec.support, module.path.string(), name,
             dl_error());
    return address;
}

OpenedModule open_module(const ModuleSpec& spec) {
    std::string looked_in;
    for (const fs::path& path : module_candidates(spec)) {
        std::error_code ec;
        if (!fs::is_regular_file(path, ec)) {
            looked_in += (looked_in.empty() ? "" : ", ") + path.string();
            continue;
        }
        OpenedModule module{path, dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL)};
        if (module.handle == nullptr)
            fail("bcid was built with {} support but the module {} cannot be loaded: {}",
                 spec.support, path.string(), dl_error());
        const int abi = module_symbol<int()>(spec, module, spec.abi_symbol)();
        if (abi != spec.abi)
            fail("the {} module {} has interface version {}, this bcid needs {}", spec.support,
                 path.string(), abi, spec.abi);
        return module;
    }
    fail("bcid was built with {} support but the module {} was not found (looked in {}); set {} "
         "to its path",
         spec.support, spec.file, looked_in, spec.env);
}

}  // namespace bcid::mesh::io::detail
