// Shared helpers of the mesh I/O tests: tiny meshes, a temporary directory, data paths, errors.
#pragma once

#include <bcid/config.hpp>
#include <bcid/source_tree.hpp>
#include <bcid/core/error.hpp>
#include <bcid/mesh/surface_mesh.hpp>
#include <bcid/mesh/tet_mesh.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

namespace bcid::mesh::io::test {

namespace fs = std::filesystem;

/// True in an AddressSanitizer build: it aborts on a huge allocation instead of throwing
/// std::bad_alloc, so tests of what a library does out of memory skip there.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kUnderAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kUnderAddressSanitizer = true;
#else
inline constexpr bool kUnderAddressSanitizer = false;
#endif
#else
inline constexpr bool kUnderAddressSanitizer = false;
#endif

/// Swaps two nodes of every negatively oriented tet.
inline void orient_positively(TetMesh& mesh) {
    for (Index t = 0; t < mesh.num_tets(); ++t)
        if (signed_volume(mesh.rest_positions, mesh.tets, t) < 0.0)
            std::swap(mesh.tets(t, 2), mesh.tets(t, 3));
}

/// Unit cube split into five tets (8 nodes), positively oriented.
inline TetMesh cube_five_tets() {
    TetMesh mesh;
    mesh.rest_positions.resize(8, 3);
    for (int i = 0; i < 8; ++i) mesh.rest_positions.row(i) << (i & 1), (i >> 1) & 1, (i >> 2) & 1;
    mesh.tets.resize(5, 4);
    mesh.tets << 0, 1, 2, 4, 3, 2, 1, 7, 5, 4, 7, 1, 6, 7, 4, 2, 1, 2, 4, 7;
    orient_positively(mesh);
    return mesh;
}

/// n x n x n cubes of six (Kuhn) tets each, side `h` (m), nodes jittered by up to 0.1 h with a
/// fixed seed so that coordinates are not short decimals.
inline TetMesh grid_mesh(int n, double h) {
    const int m = n + 1;
    const auto node = [m](int x, int y, int z) { return x + m * (y + m * z); };
    TetMesh mesh;
    mesh.rest_positions.resize(m * m * m, 3);
    std::mt19937 rng{0};
    std::uniform_real_distribution<double> jitter(-0.1 * h, 0.1 * h);
    for (int z = 0; z < m; ++z)
        for (int y = 0; y < m; ++y)
            for (int x = 0; x < m; ++x)
                mesh.rest_positions.row(node(x, y, z)) << x * h + jitter(rng), y * h + jitter(rng),
                    z * h + jitter(rng);
    const std::array<std::array<int, 3>, 6> perms{
        {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
    mesh.tets.resize(6 * n * n * n, 4);
    Index t = 0;
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x)
                for (const auto& p : perms) {
                    std::array<int, 3> c{x, y, z};
                    mesh.tets(t, 0) = node(c[0], c[1], c[2]);
                    for (int k = 0; k < 3; ++k) {
                        ++c[static_cast<size_t>(p[static_cast<size_t>(k)])];
                        mesh.tets(t, k + 1) = node(c[0], c[1], c[2]);
                    }
                    ++t;
                }
    orient_positively(mesh);
    return mesh;
}

/// Closed octahedron surface with non-trivial coordinates (m).
inline SurfaceMesh octahedron() {
    SurfaceMesh s;
    s.positions.resize(6, 3);
    s.positions << 0.0123456789, 0, 0, -0.0234567891, 0, 0, 0, 0.0345678912, 0, 0, -0.0456789123, 0,
        0, 0, 0.0567891234, 0, 0, -0.0678912345;
    s.faces.resize(8, 3);
    s.faces << 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5;
    return s;
}

/// A fresh directory under the system temporary directory, removed with its content.
class TempDir {
public:
    TempDir() {
        std::random_device device;
        m_path = fs::temp_directory_path() / ("bcid_io_test_" + std::to_string(device()));
        fs::create_directories(m_path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(m_path, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    /// Path of `name` inside the directory.
    [[nodiscard]] fs::path operator/(const std::string& name) const { return m_path / name; }
    [[nodiscard]] const fs::path& path() const { return m_path; }

private:
    fs::path m_path;
};

/// Writes `text` to `path` verbatim.
inline void write_text(const fs::path& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}

/// Copies the first `fraction` of `from`'s bytes to `to`.
inline std::string read_text(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_truncated(const fs::path& from, const fs::path& to, double fraction = 0.5) {
    std::ifstream in(from, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    bytes.resize(static_cast<size_t>(static_cast<double>(bytes.size()) * fraction));
    write_text(to, bytes);
}

/// The SOFA meshes: $BCID_DATA_DIR/sofa if set, else the shared data directory's sofa/.
inline fs::path sofa_dir() {
    const char* env = std::getenv("BCID_DATA_DIR");
    return fs::path(env && *env ? env : config::kSharedDataDir) / "sofa";
}

/// True when `path` is a .msh file and bcid was built without Gmsh (the test then skips).
inline bool msh_unavailable(const fs::path& path) {
    return !BCID_WITH_GMSH && path.extension() == ".msh";
}

/// Message of the bcid::Error thrown by `body` ("" and a test failure if none is thrown).
template <typename Body>
std::string error_message(Body&& body) {
    try {
        body();
    } catch (const Error& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected bcid::Error, got another exception: " << e.what();
        return {};
    }
    ADD_FAILURE() << "expected bcid::Error, nothing was thrown";
    return {};
}

}  // namespace bcid::mesh::io::test

/// Expects `body` to throw bcid::Error whose message contains the file name and `fragment`.
#define BCID_EXPECT_IO_ERROR(body, file, fragment)                                              \
    do {                                                                                        \
        const std::string bcid_message_ = ::bcid::mesh::io::test::error_message([&] { body; }); \
        const std::string bcid_name_ = std::filesystem::path(file).filename().string();         \
        EXPECT_NE(bcid_message_.find(bcid_name_), std::string::npos) << bcid_message_;          \
        EXPECT_NE(bcid_message_.find(fragment), std::string::npos) << bcid_message_;            \
    } while (false)
