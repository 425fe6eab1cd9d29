// Tests of read_msh_in_child with stand-in modules: a result, Gmsh's error message, a crash and
// an allocation that cannot succeed each come back to the parent, as a mesh or as an error
// naming the file; the parent goes on.
#include <bcid/mesh/io/gmsh_child.hpp>

#include "io_test_support.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <iterator>
#include <new>
#include <string>
#include <vector>

namespace bcid::mesh::io::test {
namespace {

#if BCID_WITH_GMSH

using detail::GmshFile;
using detail::GmshModule;
using detail::read_msh_in_child;

// One tet with tags 10..13 and a triangle, as a module would return them.
const BcidGmshMesh* one_tet(const char* /*path*/) {
    static const std::size_t node_tags[] = {10, 11, 12, 13};
    static const double coords[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    static const std::size_t tet_tags[] = {7};
    static const std::size_t tet_nodes[] = {10, 11, 12, 13};
    static const std::size_t tri_tags[] = {8};
    static const std::size_t tri_nodes[] = {10, 11, 12};
    static const BcidGmshElements blocks[] = {{4, 3, "Tetrahedron 4", 1, tet_tags, 4, tet_nodes},
                                              {2, 2, "Triangle 3", 1, tri_tags, 3, tri_nodes}};
    static const BcidGmshMesh mesh{nullptr, 4, node_tags, coords, 2, blocks, nullptr};
    return &mesh;
}

const BcidGmshMesh* gmsh_error(const char* /*path*/) {
    static const BcidGmshMesh mesh{"Unknown section $Bad", 0, nullptr, nullptr, 0, nullptr, nullptr};
    return &mesh;
}

const BcidGmshMesh* crash(const char* /*path*/) {
    std::raise(SIGSEGV);
    return nullptr;
}

const BcidGmshMesh* exhaust(const char* /*path*/) {
    // A petabyte: past the child's address-space limit (std::bad_alloc) and past what
    // AddressSanitizer allocates (it aborts the child).
    std::vector<char> block(std::size_t{1} << 50);
    return block.empty() ? nullptr : one_tet(nullptr);
}

// Gmsh's "Error loading" message with the path the reader was given.
const BcidGmshMesh* names_its_path(const char* path) {
    static std::string message;
    message = std::string("Error loading '") + path + "'";
    static BcidGmshMesh mesh{nullptr, 0, nullptr, nullptr, 0, nullptr, nullptr};
    mesh.error = message.c_str();
    return &mesh;
}

void free_nothing(const BcidGmshMesh* /*mesh*/) {}

GmshModule stand_in(decltype(&bcid_gmsh_read) read) {
    GmshModule module;
    module.path = "stand-in";
    module.read = read;
    module.free_mesh = free_nothing;
    return module;
}

TEST(GmshChild, ResultComesBackWhole) {
    const GmshFile file = read_msh_in_child(stand_in(one_tet), "a.msh", 100);
    EXPECT_EQ(file.node_tags, (std::vector<std::size_t>{10, 11, 12, 13}));
    ASSERT_EQ(file.coords.size(), 12U);
    EXPECT_EQ(file.coords[3], 1.0);
    EXPECT_EQ(file.coords[11], 1.0);
    ASSERT_EQ(file.elements.size(), 2U);
    EXPECT_EQ(file.elements[0].type, 4);
    EXPECT_EQ(file.elements[0].dim, 3);
    EXPECT_EQ(file.elements[0].name, "Tetrahedron 4");
    EXPECT_EQ(file.elements[0].tags, (std::vector<std::size_t>{7}));
    EXPECT_EQ(file.elements[0].node_tags, (std::vector<std::size_t>{10, 11, 12, 13}));
    EXPECT_EQ(file.elements[1].name, "Triangle 3");
    EXPECT_EQ(file.elements[1].node_tags.size(), 3U);
}

TEST(GmshChild, GmshsMessageNamesTheFile) {
    BCID_EXPECT_IO_ERROR(read_msh_in_child(stand_in(gmsh_error), "bad.msh", 100), "bad.msh",
                         "cannot read the Gmsh file: Unknown section $Bad");
}

// The reader opens the file through a link in a private folder of TMPDIR (so that Gmsh's merge
// of NAME.opt finds nothing); messages name the user's file, and the folder is gone after.
TEST(GmshChild, ReadsThroughAPrivateNameAndRemovesIt) {
    TempDir tmp;
    const char* before = std::getenv("TMPDIR");
    const std::string saved = before != nullptr ? before : "";
    ::setenv("TMPDIR", tmp.path().c_str(), 1);
    const std::string message =
        error_message([&] { (void)read_msh_in_child(stand_in(names_its_path), "user.msh", 100); });
    const std::size_t left = static_cast<std::size_t>(std::distance(fs::directory_iterator(tmp.path()), {}));
    if (before != nullptr) ::setenv("TMPDIR", saved.c_str(), 1);
    else ::unsetenv("TMPDIR");
    EXPECT_NE(message.find("user.msh: cannot read the Gmsh file: Error loading 'user.msh'"), std::string::npos)
        << message;
    EXPECT_EQ(message.find("bcid-msh-"), std::string::npos) << message;
    EXPECT_EQ(left, 0U);
}

TEST(GmshChild, ACrashIsAnErrorAndTheParentGoesOn) {
    BCID_EXPECT_IO_ERROR(read_msh_in_child(stand_in(crash), "crash.msh", 100), "crash.msh",
                         "Gmsh's reader died of signal");
    // The parent still reads the next file.
    EXPECT_EQ(read_msh_in_child(stand_in(one_tet), "a.msh", 100).node_tags.size(), 4U);
}

TEST(GmshChild, ExhaustedMemoryIsAnError) {
    BCID_EXPECT_IO_ERROR(read_msh_in_child(stand_in(exhaust), "huge.msh", 100), "huge.msh",
                         "cannot read the Gmsh file: Gmsh's reader");
}

#endif

}  // namespace
}  // namespace bcid::mesh::io::test
