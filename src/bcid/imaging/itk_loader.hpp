// Loading the ITK module libbcid_itk.so (itk_module.hpp) on the first image read or written.
#pragma once

#include "itk_module.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace bcid::imaging::detail {

/// Entry points of the loaded module and the file they come from.
struct ItkModule {
    std::filesystem::path path;
    decltype(&bcid_itk_read_header) read_header = nullptr;
    decltype(&bcid_itk_read) read = nullptr;
    decltype(&bcid_itk_free_image) free_image = nullptr;
    decltype(&bcid_itk_write) write = nullptr;
    decltype(&bcid_itk_free_error) free_error = nullptr;
};

/// Paths where the module is looked for, in order (mesh/io/module_loader.hpp); $BCID_ITK_MODULE
/// alone when it is set and not empty.
std::vector<std::filesystem::path> itk_module_candidates();

/// Loads the first candidate that exists (new on each call, never unloaded); throws bcid::Error
/// when none exists, it cannot be loaded, or it has another interface version.
ItkModule load_itk_module();

/// The module, loaded by the first call that succeeds (thread-safe) and kept for the process;
/// throws bcid::Error "<source>: cannot <action>: ..." when it cannot be.
const ItkModule& itk_module(const std::string& source, const char* action);

}  // namespace bcid::imaging::detail
