// Loading the ITK module with dlopen, so that ITK's image I/O libraries load only when an image
// is read or written.
#include "itk_loader.hpp"

#include <bcid/config.hpp>
#include <bcid/core/error.hpp>
#include <bcid/mesh/io/module_loader.hpp>

namespace bcid::imaging::detail {

namespace fs = std::filesystem;
using mesh::io::detail::ModuleSpec;

namespace {

constexpr ModuleSpec kItk{config::kItkModuleFile, "BCID_ITK_MODULE", "image I/O (ITK)", "bcid_itk_abi",
                          kItkModuleAbi};

}  // namespace

std::vector<fs::path> itk_module_candidates() { return mesh::io::detail::module_candidates(kItk); }

ItkModule load_itk_module() {
    using mesh::io::detail::module_symbol;
    const mesh::io::detail::OpenedModule opened = mesh::io::detail::open_module(kItk);
    ItkModule module;
    module.path = opened.path;
    module.read_header = module_symbol<decltype(bcid_itk_read_header)>(kItk, opened, "bcid_itk_read_header");
    module.read = module_symbol<decltype(bcid_itk_read)>(kItk, opened, "bcid_itk_read");
    module.free_image = module_symbol<decltype(bcid_itk_free_image)>(kItk, opened, "bcid_itk_free_image");
    module.write = module_symbol<decltype(bcid_itk_write)>(kItk, opened, "bcid_itk_write");
    module.free_error = module_symbol<decltype(bcid_itk_free_error)>(kItk, opened, "bcid_itk_free_error");
    return module;
}

const ItkModule& itk_module(const std::string& source, const char* action) {
    return mesh::io::detail::module_once<&load_itk_module>(source, action);
}

}  // namespace bcid::imaging::detail
