// The back-ends of this build, read from the headers it was compiled against.
#include "build_info.hpp"

#include <bcid/config.hpp>
#include <bcid/linalg/blas_threads.hpp>

#include <fmt/format.h>
#include <oneapi/tbb/version.h>
#include <zlib.h>

#include <Eigen/Core>

#if BCID_WITH_CHOLMOD
#include <cholmod.h>
#endif

namespace bcid {

namespace {

BuildInfo make_build_info() {
    BuildInfo info;
    info.version = config::kVersion;
    info.licence = config::kLicence;
    auto& b = info.backends;
#if BCID_WITH_CHOLMOD
    b.push_back({"sparse Cholesky", "CHOLMOD (SuiteSparse), supernodal and simplicial",
                 fmt::format("{}.{}.{}", CHOLMOD_MAIN_VERSION, CHOLMOD_SUB_VERSION,
                             CHOLMOD_SUBSUB_VERSION),
                 "GPL-2.0-or-later", true});
    {
        // Which BLAS the loader gave this process (Debian's alternatives pick the flavour).
        const linalg::BlasInfo& blas = linalg::blas_info_with_one_blas_thread();
        const auto word = blas.config.find(' ');
        const std::string version =
            word == std::string::npos ? "" : blas.config.substr(word + 1, blas.config.find(' ', word + 1) - word - 1);
        b.push_back({"dense kernels of CHOLMOD", fmt::format("BLAS and LAPACK: {}", linalg::describe(blas)), version,
                     "BSD-3-Clause", false});
    }
#else
    b.push_back({"sparse Cholesky", "Eigen SimplicialLDLT",
                 fmt::format("{}.{}.{}", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION,
                             EIGEN_MINOR_VERSION),
                 "MPL-2.0", false});
#endif
#if BCID_WITH_GMSH
    b.push_back({".msh I/O", "Gmsh SDK (module libbcid_gmsh.so, loaded on first .msh use)",
                 config::kGmshVersion, "GPL-2.0-or-later", true});
#else
    b.push_back({".msh I/O", "none (.msh files are refused)", "", "", false});
#endif
#if BCID_WITH_CGAL
    b.push_back({"tetrahedral meshing of images and surfaces", "CGAL Mesh_3 (header-only)",
                 config::kCgalVersion, "GPL-3.0-or-later", true});
#else
    b.push_back({"tetrahedral meshing of images and surfaces", "none (bcid mesh image and bcid "
                 "mesh surface are refused)", "", "", false});
#endif
#if BCID_WITH_IMAGING
    b.push_back({"image I/O (NIfTI, NRRD, MetaImage)", "ITK (module libbcid_itk.so, loaded on first use)",
                 config::kItkVersion, "Apache-2.0", false});
#else
    b.push_back({"image I/O", "none (the image commands are refused)", "", "", false});
#endif
    b.push_back({"mesh and surface I/O", "VTK (STL and OBJ: module libbcid_vtk_geometry.so, loaded on first use)",
                 config::kVtkVersion, "BSD-3-Clause", false});
    b.push_back({"linear algebra", "Eigen",
                 fmt::format("{}.{}.{}", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION,
                             EIGEN_MINOR_VERSION),
                 "MPL-2.0", false});
    b.push_back({"threads", "oneTBB", TBB_VERSION_STRING, "Apache-2.0", false});
    b.push_back({"compressed VTK XML checks", "zlib", zlibVersion(), "Zlib", false});
    b.push_back({"formatting", "fmt",
                 fmt::format("{}.{}.{}", FMT_VERSION / 10000, FMT_VERSION / 100 % 100,
                             FMT_VERSION % 100),
                 "MIT", false});
    b.push_back({"nearest neighbours", "nanoflann (header-only)", "", "BSD-2-Clause", false});
    return info;
}

}  // namespace

const BuildInfo& build_info() {
    static const BuildInfo info = make_build_info();
    return info;
}

std::string build_info_text() {
    const BuildInfo& info = build_info();
    std::string gpl;
    int copyleft = 0;
    for (const Backend& b : info.backends)
        if (b.copyleft) {
            gpl += (gpl.empty() ? "" : ", ") + b.name.substr(0, b.name.find(' '));
            ++copyleft;
        }
    std::string out = fmt::format("bcid {}\n", info.version);
    if (gpl.empty())
        out += fmt::format("licence of this build: {} (no copyleft library linked)\n", info.licence);
    else
        out += fmt::format(
            "licence of this build: {} (bcid's own code is BSD-3-Clause; this build links {}, "
            "{} GPL: the binaries are a combined work under the GPL; configure with "
            "-DBCID_WITH_CHOLMOD=OFF -DBCID_WITH_GMSH=OFF -DBCID_WITH_CGAL=OFF for a BSD-3-Clause "
            "build)\n",
            info.licence, gpl, copyleft > 1 ? "which are" : "which is");
    out += "back-ends:\n";
    for (const Backend& b : info.backends) {
        out += fmt::format("  {}: {}", b.role, b.name);
        if (!b.version.empty()) out += " " + b.version;
        if (!b.licence.empty()) out += fmt::format(" ({})", b.licence);
        out += '\n';
    }
    return out;
}

}  // namespace bcid
