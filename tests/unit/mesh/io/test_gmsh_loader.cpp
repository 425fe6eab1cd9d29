// Tests of the Gmsh module loader: lookup order, $BCID_GMSH_MODULE, clear errors.
#include <bcid/mesh/io/gmsh_loader.hpp>

#include "io_test_support.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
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

TEST(GmshLoader, LooksInTheBuildTreeThenTheInstallDirectory) {
    const ScopedEnv env(kEnv, std::nullopt);
    const std::vector<fs::path> expected{config::kGmshModuleBuildPath,
                                         config::kGmshModuleInstallPath};
    EXPECT_EQ(gmsh_module_candidates(), expected);
    const ScopedEnv empty(kEnv, "");
    EXPECT_EQ(gmsh_module_candidates(), expected);
}

TEST(GmshLoader, FindsTheModuleOfTheBuildTree) {
    const ScopedEnv env(kEnv, std::nullopt);
    const detail::GmshModule module = load_gmsh_module();
    EXPECT_EQ(module.path, fs::path(config::kGmshModuleBuildPath));
    EXPECT_EQ(module.path.filename(), "libbcid_gmsh.so");
    EXPECT_NE(module.read, nullptr);
    EXPECT_NE(module.free_mesh, nullptr);
    EXPECT_NE(module.write, nullptr);
    EXPECT_NE(module.free_error, nullptr);
}

TEST(GmshLoader, UsesOnlyTheModuleNamedByTheEnvironment) {
    const ScopedEnv env(kEnv, config::kGmshModuleBuildPath);
    EXPECT_EQ(gmsh_module_candidates(), std::vector<fs::path>{config::kGmshModuleBuildPath});
    EXPECT_EQ(load_gmsh_module().path, fs::path(config::kGmshModuleBuildPath));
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
