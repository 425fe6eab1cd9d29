// libFuzzer target for one input the tool parses, chosen by the executable's name (fuzz_<name>,
// fuzz/CMakeLists.txt): the input is written to a file under /dev/shm with the target's extension
// and read the way the CLI reads it. A bcid::Error is the expected answer to bad input; anything else (a crash, a
// sanitizer report, another exception, a leak) is a finding.
#include "config/parse_registration.hpp"
#include "config/parse_scene.hpp"

#include <bcid/config.hpp>
#include <bcid/core/error.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/mesh/io/read_arrays.hpp>
#include <bcid/mesh/io/read_mesh.hpp>
#include <bcid/mesh/io/read_surface.hpp>
#include <bcid/mesh/io/read_target.hpp>
#include <bcid/mesh/io/write_surface.hpp>
#if BCID_WITH_IMAGING
#include <bcid/imaging/image_io.hpp>
#endif
#if BCID_WITH_GMSH
#include "gmsh_fork_server.hpp"
#endif

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include <unistd.h>

namespace {

namespace fs = std::filesystem;

enum class Kind { Scene, Registration, Mesh, Surface, Target, Image };

struct Input {
    std::string_view name;
    Kind kind;
    const char* extension;
};

constexpr Input kInputs[] = {
    {"scene_json", Kind::Scene, ".json"},     {"registration_json", Kind::Registration, ".json"},
    {"mesh_vtu", Kind::Mesh, ".vtu"},         {"mesh_vtk", Kind::Mesh, ".vtk"},
    {"mesh_msh", Kind::Mesh, ".msh"},         {"surface_stl", Kind::Surface, ".stl"},
    {"surface_obj", Kind::Surface, ".obj"},   {"surface_ply", Kind::Surface, ".ply"},
    {"surface_vtp", Kind::Surface, ".vtp"},   {"surface_vtu", Kind::Surface, ".vtu"},
    {"surface_vtk", Kind::Surface, ".vtk"},
    {"cloud_xyz", Kind::Target, ".xyz"},      {"cloud_csv", Kind::Target, ".csv"},
    {"image_nii", Kind::Image, ".nii"},       {"image_nii_gz", Kind::Image, ".nii.gz"},
    {"image_nrrd", Kind::Image, ".nrrd"},     {"image_mha", Kind::Image, ".mha"},
};

const Input* g_input = nullptr;

// The directory of this process's files: the input, and the mesh and target JSON inputs name.
// Its name has the same length in every process (mkdtemp's six letters, not the process id):
// the paths in messages then take the same branches of the instrumented code in every run, so
// that a fixed seed gives the same corpus on every machine (with the pid, one more digit was one
// more edge at the first input, and CI's corpus parted from this machine's from there).
const fs::path& work_dir() {
    static const fs::path dir = [] {
        char name[] = "/dev/shm/bcid-fuzz-XXXXXX";
        if (::mkdtemp(name) == nullptr) {
            std::perror("fuzz target: mkdtemp under /dev/shm");
            std::abort();
        }
        return fs::path(name);
    }();
    return dir;
}

bool verbose() {
    static const bool on = std::getenv("BCID_FUZZ_VERBOSE") != nullptr;
    return on;
}

void remove_work_dir() {
    std::error_code ec;
    fs::remove_all(work_dir(), ec);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** argv) {
    const std::string program = fs::path((*argv)[0]).filename().string();
    for (const Input& input : kInputs)
        if (program == "fuzz_" + std::string(input.name)) g_input = &input;
    if (g_input == nullptr) {
        std::fprintf(stderr, "%s: not a fuzz target name (fuzz_<input>, fuzz/CMakeLists.txt)\n",
                     program.c_str());
        std::exit(2);
    }
    fs::create_directories(work_dir());
    std::atexit(remove_work_dir);
#if BCID_WITH_GMSH
    // Before libFuzzer's and the sanitizers' memory grows: the readers fork from a small process.
    if (g_input->name == "mesh_msh" && std::getenv("BCID_FUZZ_NO_FORK_SERVER") == nullptr)
        bcid::fuzz::start_gmsh_fork_server(BCID_FUZZ_MSH_WARM_UP);
#endif
    if (g_input->kind == Kind::Scene || g_input->kind == Kind::Registration) {
        // The seeds name "beam.vtu" and "target.stl" next to the config: the beam and its surface.
        const fs::path beam = fs::path(BCID_FUZZ_EXAMPLES_DIR) / "beam.vtu";
        fs::copy_file(beam, work_dir() / "beam.vtu", fs::copy_options::overwrite_existing);
        const bcid::mesh::TetMesh mesh = bcid::mesh::io::read_mesh(beam);
        bcid::mesh::io::write_surface(
            work_dir() / "target.stl",
            bcid::mesh::extract_boundary(mesh.tets, mesh.num_nodes()).compact(mesh.rest_positions));
    }
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const fs::path input = work_dir() / (std::string("input") + g_input->extension);
    {
        std::ofstream out(input, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    }
    try {
        switch (g_input->kind) {
            case Kind::Scene:
                (void)bcid::app::parse_scene(input);
                break;
            case Kind::Registration: {
                bcid::app::RegisterFlags flags;
                flags.config = input.string();
                (void)bcid::app::parse_registration(flags);
                break;
            }
            case Kind::Mesh:
                if (input.extension() == ".msh")
                    (void)bcid::mesh::io::read_mesh(input);
                else
                    (void)bcid::mesh::io::read_arrays(input);  // read_mesh, then every array
                break;
            case Kind::Surface:
                try {
                    (void)bcid::mesh::io::read_surface(input);
                } catch (const bcid::Error&) {
                }
                (void)bcid::mesh::io::read_target(input);  // the same file as a registration target
                break;
            case Kind::Target:
                (void)bcid::mesh::io::read_target(input);
                break;
            case Kind::Image:
#if BCID_WITH_IMAGING
                (void)bcid::imaging::read_image(input);
#endif
                break;
        }
    } catch (const bcid::Error& e) {
        // The expected answer to bad input; BCID_FUZZ_VERBOSE=1 shows it (to check the seeds).
        if (verbose()) std::fprintf(stderr, "bcid::Error: %s\n", e.what());
    }
    return 0;
}
