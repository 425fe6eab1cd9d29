// Tests of the module loaders (Gmsh, VTK geometry): lookup order, $BCID_GMSH_MODULE and
// $BCID_VTK_GEOMETRY_MODULE, clear errors.
#include <bcid/mesh/io/gmsh_loader.hpp>
#include <bcid/mesh/io/read_surface.hpp>
#include <bcid/mesh/io/vtk_geometry_loader.hpp>
#include <bcid/mesh/io/write_surface.hpp>

#include "io_test_support.hpp"
#include "support/scoped_env.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <optional>
#include <string>
#include <vector>

namespace bcid::mesh::io::test {
namespace {

using bcid::test::ScopedEnv;

// The test program lives in build/tests/; the build tree's modules in build/lib/bcid/.
fs::path build_tree_module(const char* file) {
    return (fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "lib" / "bcid" / file)
        .lexically_normal();
}

constexpr const char* kGeometryEnv = "BCID_VTK_GEOMETRY_MODULE";

TEST(VtkGeometryLoader, FindsTheModuleOfTheBuildTreeBesideTheGmshOne) {
    const ScopedEnv env(kGeometryEnv, std::nullopt);
    const fs::path expected = build_tree_module(config::kVtkGeometryModuleFile);
    const std::vector<fs::path> candidates = detail::vtk_geometry_module_candidates();
    EXPECT_NE(std::find(candidates.begin(), candidates.end(), expected), candidates.end());
    EXPECT_EQ(candidates.back(), fs::path(config::kModuleInstallDir) / config::kVtkGeometryModuleFile);
    const detail::VtkGeometryModule module = detail::load_vtk_geometry_module();
    EXPECT_EQ(module.path, expected);
    EXPECT_EQ(module.path.filename(), "libbcid_vtk_geometry.so");
    EXPECT_NE(module.stl_reader, nullptr);
    EXPECT_NE(module.obj_reader, nullptr);
    EXPECT_NE(module.stl_writer, nullptr);
    EXPECT_NE(module.obj_writer, nullptr);
}

TEST(VtkGeometryLoader, MissingModuleIsAClearErrorNamingTheVariable) {
    const TempDir dir;
    const fs::path missing = dir / "libbcid_vtk_geometry.so";
    const ScopedEnv env(kGeometryEnv, missing.string());
    EXPECT_EQ(detail::vtk_geometry_module_candidates(), std::vector<fs::path>{missing});
    const std::string message = error_message([] { detail::load_vtk_geometry_module(); });
    EXPECT_NE(message.find("bcid was built with STL and OBJ support but the module "
                           "libbcid_vtk_geometry.so was not found (looked in " +
                           missing.string() + "); set BCID_VTK_GEOMETRY_MODULE to its path"),
              std::string::npos)
        << message;
}

TEST(VtkGeometryLoader, AFileThatIsNotAModuleIsAClearError) {
    const TempDir dir;
    const fs::path text = dir / "libbcid_vtk_geometry.so";
    write_text(text, "not a shared object\n");
    const ScopedEnv env(kGeometryEnv, text.string());
    const std::string message = error_message([] { detail::load_vtk_geometry_module(); });
    EXPECT_NE(message.find("the module " + text.string() + " cannot be loaded"), std::string::npos)
        << message;
}

TEST(VtkGeometryLoader, StlAndObjRoundTripThroughTheModule) {
    const TempDir dir;
    SurfaceMesh square;
    square.positions.resize(4, 3);
    square.positions << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0.5;
    square.faces.resize(2, 3);
    square.faces << 0, 1, 2, 0, 2, 3;
    for (const char* name : {"square.stl", "square.obj"}) {
        write_surface(dir / name, square, {});
        const SurfaceMesh back = read_surface(dir / name);
        ASSERT_EQ(back.num_faces(), 2) << name;
        ASSERT_EQ(back.num_vertices(), 4) << name;  // STL's corners merged
        // Single precision on disk (binary STL, OBJ's text as VTK writes it).
        for (Index f = 0; f < 2; ++f)
            for (int a = 0; a < 3; ++a)
                EXPECT_LT((back.positions.row(back.faces(f, a)) - square.positions.row(square.faces(f, a))).norm(), 1e-6)
                    << name;
    }
}

// The process's mapped files name the module once it is loaded.
bool module_is_mapped(const char* file) {
    std::ifstream maps("/proc/self/maps");
    for (std::string line; std::getline(maps, line);)
        if (line.find(file) != std::string::npos) return true;
    return false;
}

TEST(VtkGeometryLoader, LoadedAheadOnAThreadOfItsOwn) {
    const ScopedEnv env(kGeometryEnv, std::nullopt);
    std::future<void> loading = load_stl_obj_module_async();
    ASSERT_TRUE(loading.valid());
    loading.get();  // a failure would be the write's to report; there is none here
    EXPECT_TRUE(module_is_mapped(config::kVtkGeometryModuleFile));
    const TempDir dir;
    SurfaceMesh triangle;
    triangle.positions = MatX3::Identity(3, 3);
    triangle.faces = MatX3i(1, 3);
    triangle.faces << 0, 1, 2;
    write_surface(dir / "triangle.stl", triangle, {});
    EXPECT_EQ(read_surface(dir / "triangle.stl").num_faces(), 1);
}

#if BCID_WITH_GMSH

using detail::gmsh_module_candidates;
using detail::load_gmsh_module;

constexpr const char* kEnv = "BCID_GMSH_MODULE";

fs::path build_tree_module() { return build_tree_module(config::kGmshModuleFile); }

TEST(GmshLoader, LooksBesideTheBinaryThenInTheInstallDirectory) {
    const ScopedEnv env(kEnv, std::nullopt);
    const fs::path dir = fs::read_symlink("/proc/self/exe").parent_path();
    // In this order, each once (from build/tests/ the install layout's ../lib/bcid is the build
    // tree's module).
    std::vector<fs::path> expected;
    for (const fs::path& p :
         {dir / config::kModuleDirFromBin, dir / "bcid", dir / "lib" / "bcid", dir / ".." / "lib" / "bcid",
          dir / config::kModuleDirFromPython, dir / ".." / ".." / "lib" / "bcid",
          fs::path(config::kModuleInstallDir)}) {
        const fs::path module = (p / config::kGmshModuleFile).lexically_normal();
        if (std::find(expected.begin(), expected.end(), module) == expected.end()) expected.push_back(module);
    }
    EXPECT_NE(std::find(expected.begin(), expected.end(), build_tree_module()), expected.end());
    EXPECT_EQ(expected.back(), fs::path(config::kModuleInstallDir) / config::kGmshModuleFile);
    EXPECT_EQ(gmsh_module_candidates(), expected);
    const ScopedEnv empty(kEnv, "");
    EXPECT_EQ(gmsh_module_candidates(), expected);
    // Relative to the binary: an installed tree moved elsewhere still finds its module.
    EXPECT_TRUE(fs::path(config::kModuleDirFromBin).is_relative()) << config::kModuleDirFromBin;
}

TEST(GmshLoader, FindsTheModuleOfTheBuildTree) {
    const ScopedEnv env(kEnv, std::nullopt);
    const detail::GmshModule module = load_gmsh_module();
    EXPECT_EQ(module.path, build_tree_module());
    EXPECT_EQ(module.path.filename(), "libbcid_gmsh.so");
    EXPECT_NE(module.read, nullptr);
    EXPECT_NE(module.free_mesh, nullptr);
    EXPECT_NE(module.write, nullptr);
    EXPECT_NE(module.free_error, nullptr);
}

TEST(GmshLoader, UsesOnlyTheModuleNamedByTheEnvironment) {
    const ScopedEnv env(kEnv, build_tree_module().string());
    EXPECT_EQ(gmsh_module_candidates(), std::vector<fs::path>{build_tree_module()});
    EXPECT_EQ(load_gmsh_module().path, build_tree_module());
}

TEST(GmshLoader, MissingModuleNamedByTheEnvironmentIsAClearError) {
    const TempDir dir;
    const fs::path missing = dir / "libbcid_gmsh.so";
    const ScopedEnv env(kEnv, missing.string());
    const std::string message = error_message([] { load_gmsh_module(); });
    EXPECT_NE(message.find("bcid was built with Gmsh support but the module libbcid_gmsh.so was "
                           "not found (looked in " +
                           missing.string() + ")"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find(kEnv), std::string::npos) << message;
}

TEST(GmshLoader, FileThatIsNotAModuleIsAClearError) {
    const TempDir dir;
    const fs::path text = dir / "libbcid_gmsh.so";
    write_text(text, "not a shared object\n");
    const ScopedEnv env(kEnv, text.string());
    const std::string message = error_message([] { load_gmsh_module(); });
    EXPECT_NE(message.find("the module " + text.string() + " cannot be loaded"), std::string::npos)
        << message;
}

#endif

}  // namespace
}  // namespace bcid::mesh::io::test
