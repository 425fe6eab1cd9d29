// What a build of bcid carries: its version, the back-ends it was built with and the licence of
// the binaries as built (bcid --version, summary.json).
#pragma once

#include <string>
#include <vector>

namespace bcid {

/// One library a build links or loads, with the part of bcid it serves.
struct Backend {
    std::string role;     ///< what bcid uses it for ("sparse Cholesky", ".msh I/O", ...)
    std::string name;     ///< the library ("CHOLMOD (SuiteSparse)")
    std::string version;  ///< as the headers or the build configuration give it
    std::string licence;  ///< SPDX identifier
    bool copyleft = false;
};

/// The build's identity.
struct BuildInfo {
    std::string version;            ///< bcid's version
    std::string licence;            ///< SPDX identifier of the binaries as built
    std::vector<Backend> backends;  ///< every library linked or loaded, in a fixed order
};

/// The build's back-ends and licence (fixed at compile time).
const BuildInfo& build_info();

/// Several lines for `bcid --version`: version, licence (with the reason when GPL), back-ends.
std::string build_info_text();

}  // namespace bcid
