// Tests of the Gmsh module loader: lookup order, $BCID_GMSH_MODULE, clear errors.
#include <bcid/mesh/io/gmsh_loader.hpp>

#include "io_test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace bcid::mesh::io::test {
namespace {

#if BCID_WITH_GMSH

using detail::gmsh_module_candidates;
using detail::load_gmsh_module;

// Sets (or, with nullopt, unsets) an environment variable for the scope of a test.
class ScopedEnv {
public:
    ScopedEnv(const char* name, const std::optional<std::string>& value) : m_name(name) {
        if (const char* old = std::getenv(name)) m_old = old;
        if (value)
            setenv(name, value->c_str(), 1);
        else
            unsetenv(name);
    }
    ~ScopedEnv() {
        if (m_old)
            setenv(m_name, m_old->c_str(), 1);
        else
            unsetenv(m_name);
    }
    ScopedEnv(const ScopedEnv&) = delete;
    ScopedEnv& operator=(const ScopedEnv&) = delete;

private:
    const char* m_name;
    std::optional<std::string> m_old;
};

constexpr const char* kEnv = "BCID_GMSH_MODULE";

// The test program lives in build/tests/; the build tree's module in build/lib/bcid/.
fs::path build_tree_module() {
    return (fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "lib" / "bcid" /
            config::kGmshModuleFile)
        .lexically_normal();
}

TEST(GmshLoader, LooksBesideTheBinaryThenInTheInstallDirectory) {
    const ScopedEnv env(kEnv, std::nullopt);
    const fs::path dir = fs::read_symlink("/proc/self/exe").parent_path();
    // In this order, each once (from build/tests/ the install layout's ../lib/bcid is the build
    // tree's module).
    std::vector<fs::path> expected;
    for (const fs::path& p :
         {dir / config::kGmshModuleDirFromBin, dir / "bcid", dir / "lib" / "bcid", dir / ".." / "lib" / "bcid",
          dir / config::kGmshModuleDirFromPython, dir / ".." / ".." / "lib" / "bcid",
          fs::path(config::kGmshModuleInstallDir)}) {
        const fs::path module = (p / config::kGmshModuleFile).lexically_normal();
        if (std::find(expected.begin(), expected.end(), module) == expected.end()) expected.push_back(module);
    }
    EXPECT_NE(std::find(expected.begin(), expected.end(), build_tree_module()), expected.end());
    EXPECT_EQ(expected.back(), fs::path(config::kGmshModuleInstallDir) / config::kGmshModuleFile);
    EXPECT_EQ(gmsh_module_candidates(), expected);
    const ScopedEnv empty(kEnv, "");
    EXPECT_EQ(gmsh_module_candidates(), expected);
    // Relative to the binary: an installed tree moved elsewhere still finds its module.
    EXPECT_TRUE(fs::path(config::kGmshModuleDirFromBin).is_relative()) << config::kGmshModuleDirFromBin;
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
