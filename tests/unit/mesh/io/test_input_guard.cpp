// Tests of the input guards: file size, declared counts of XML, PLY and MSH files, cell lists,
// and exceptions of reading libraries turned into bcid::Error.
#include <bcid/mesh/io/input_guard.hpp>

#include <bcid/core/input_limits.hpp>
#include <bcid/mesh/io/read_mesh.hpp>
#include <bcid/mesh/io/read_surface.hpp>
#include <bcid/mesh/io/read_target.hpp>
#include <bcid/mesh/io/write_mesh.hpp>

#include "io_test_support.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>

namespace bcid::mesh::io::test {
namespace {

constexpr double kFailFastSeconds = 1.0;  // a refused 10 GB file is refused from its size

TEST(InputGuard, RefusesA10GigabyteFileFromItsSize) {
    TempDir dir;
    const fs::path path = dir / "huge.vtu";
    std::ofstream(path).put('<');
    fs::resize_file(path, std::uintmax_t{10} << 30);  // sparse: no disk space used
    const auto start = std::chrono::steady_clock::now();
    BCID_EXPECT_IO_ERROR(read_mesh(path), path, "larger than bcid reads (4 GiB)");
    BCID_EXPECT_IO_ERROR(read_target(dir / "huge.vtu"), path, "");
    fs::rename(path, dir / "huge.xyz");
    BCID_EXPECT_IO_ERROR(read_target(dir / "huge.xyz"), dir / "huge.xyz", "larger than bcid reads");
    const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
    EXPECT_LT(elapsed.count(), kFailFastSeconds);
}

TEST(InputGuard, RefusesAnEmptyFile) {
    TempDir dir;
    write_text(dir / "empty.vtu", "");
    BCID_EXPECT_IO_ERROR(detail::check_input_file(dir / "empty.vtu"), dir / "empty.vtu",
                         "the file is empty");
}

TEST(InputGuard, PlyHeadersMustDeclareWhatTheFileHolds) {
    TempDir dir;
    const std::string body = "property float x\nproperty float y\nproperty float z\n"
                             "element face 1\nproperty list uchar int vertex_indices\n"
                             "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    write_text(dir / "ok.ply", "ply\nformat ascii 1.0\nelement vertex 3\n" + body);
    EXPECT_EQ(read_surface(dir / "ok.ply").num_faces(), 1);
    write_text(dir / "many.ply", "ply\nformat ascii 1.0\nelement vertex 3000\n" + body);
    BCID_EXPECT_IO_ERROR(read_surface(dir / "many.ply"), dir / "many.ply", "the file has");
    write_text(dir / "huge.ply", "ply\nformat ascii 1.0\nelement vertex 100000000\n" + body);
    BCID_EXPECT_IO_ERROR(read_surface(dir / "huge.ply"), dir / "huge.ply", "more than bcid reads");
    write_text(dir / "type.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty quad x\n" + body);
    BCID_EXPECT_IO_ERROR(read_surface(dir / "type.ply"), dir / "type.ply", "unknown type 'quad'");
    write_text(dir / "format.ply", "ply\nformat utf8 1.0\nelement vertex 3\n" + body);
    BCID_EXPECT_IO_ERROR(read_surface(dir / "format.ply"), dir / "format.ply", "unknown PLY format");
}

TEST(InputGuard, MshCountsMustFitTheLimitsAndTheFile) {
    TempDir dir;
    write_text(dir / "nodes.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n100000000\n"
                                  "1 0 0 0\n$EndNodes\n");
    BCID_EXPECT_IO_ERROR(detail::check_msh_input(dir / "nodes.msh"), dir / "nodes.msh", "100000000 nodes");
    write_text(dir / "elements.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Elements\n"
                                     "1 90000 1 90000\n$EndElements\n");
    BCID_EXPECT_IO_ERROR(detail::check_msh_input(dir / "elements.msh"), dir / "elements.msh", "90000 elements");
    write_text(dir / "entities.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n"
                                     "99999 0 0 0\n$EndEntities\n");
    BCID_EXPECT_IO_ERROR(detail::check_msh_input(dir / "entities.msh"), dir / "entities.msh",
                         "$Entities declares 99999 entities");
}

// Gmsh reads a file named .msh that does not start as a mesh file as a .geo script, and System
// in a script runs a shell command: bcid refuses such a file before Gmsh sees it (with or
// without Gmsh in the build).
TEST(InputGuard, AScriptNamedMshIsRefusedAndNotRun) {
    TempDir dir;
    const fs::path marker = dir / "ran";
    const std::string script = "System \"touch " + marker.string() + "\";\n";
    for (const std::string& text : {script, "\n$MeshFormat\n" + script, " $MeshFormat\n" + script,
                                    std::string("$PostFormat\n1.4 0 8\n$EndPostFormat\n"), "$MESHFORMAT\n" + script}) {
        write_text(dir / "script.msh", text);
        BCID_EXPECT_IO_ERROR(detail::check_msh_input(dir / "script.msh"), dir / "script.msh",
                             "cannot read the Gmsh file: it does not start with $MeshFormat");
        if (BCID_WITH_GMSH)
            BCID_EXPECT_IO_ERROR(read_mesh(dir / "script.msh"), dir / "script.msh",
                                 "cannot read the Gmsh file: it does not start with $MeshFormat");
        EXPECT_FALSE(fs::exists(marker)) << text;
    }
    // What Gmsh takes as a mesh file gets past the check (the SOFA meshes start with $NOD).
    for (const char* start : {"$MeshFormat\n2.2 0 8\n$EndMeshFormat\n", "$NOD\n0\n$ENDNOD\n", "$Comments\n"}) {
        write_text(dir / "start.msh", start);
        try {
            detail::check_msh_input(dir / "start.msh");
        } catch (const Error& e) {
            EXPECT_EQ(std::string(e.what()).find("does not start with"), std::string::npos) << start;
        }
    }
}

// The fuzzer's finding inside Gmsh: an entity record of a binary MSH 4.1 file makes Gmsh
// allocate 1.2e17 bytes. Gmsh reads in a child process (gmsh_child.hpp): the allocation fails
// there (std::bad_alloc, or AddressSanitizer aborting the child) and the parent's error names
// the file.
TEST(InputGuard, GmshOutOfMemoryIsAnErrorNamingTheFile) {
    const fs::path path =
        fs::path(config::kTestDataDir) / "fuzz_findings" / "mesh_msh-entities-count.msh";
    if (msh_unavailable(path)) GTEST_SKIP() << "built without Gmsh";
    BCID_EXPECT_IO_ERROR(read_mesh(path), path, "cannot read the Gmsh file");
}

TEST(InputGuard, LibraryExceptionsBecomeErrorsNamingTheFile) {
    BCID_EXPECT_IO_ERROR(detail::guard_library_call("a.vtu", "cannot read",
                                                    [] { throw std::bad_alloc(); }),
                         "a.vtu", "out of memory");
    BCID_EXPECT_IO_ERROR(detail::guard_library_call("a.vtu", "cannot read",
                                                    [] { throw std::length_error("vector"); }),
                         "a.vtu", "cannot read: vector");
    EXPECT_EQ(detail::guard_library_call("a.vtu", "cannot read", [] { return 7; }), 7);
}

}  // namespace
}  // namespace bcid::mesh::io::test
