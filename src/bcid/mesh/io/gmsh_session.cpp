// Reading and writing .msh through the Gmsh module (gmsh_module.hpp), loaded on first use.
#include "gmsh_session.hpp"

#include <bcid/config.hpp>
#include <bcid/core/error.hpp>

#if BCID_WITH_GMSH
#include "gmsh_child.hpp"
#include "gmsh_loader.hpp"
#include "input_guard.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numeric>
#include <span>
#include <string>
#include <vector>
#endif

namespace bcid::mesh::io::detail {

namespace fs = std::filesystem;

#if BCID_WITH_GMSH

namespace {

// The Gmsh module, or bcid::Error naming `source` when it cannot be found or loaded.
const GmshModule& module_for(const std::string& source, const char* action) {
    try {
        return gmsh_module();
    } catch (const Error& e) {
        fail("{}: cannot {} .msh: {}", source, action, e.what());
    }
}

constexpr int kGmshTet4 = 4;  // MSH element type of the 4-node tetrahedron

}  // namespace

TetMesh read_msh(const fs::path& path, double scale) {
    const std::string source = path.string();
    check_msh_input(path);
    const GmshModule& gmsh = module_for(source, "read");
    std::error_code ec;
    const auto file_size = static_cast<std::size_t>(fs::file_size(path, ec));
    const GmshFile file = read_msh_in_child(gmsh, source, ec ? 0 : file_size);
    const std::span<const std::size_t> node_tags(file.node_tags);
    const std::span<const double> coords(file.coords);

    // Gmsh lists nodes by model entity; sort by tag to recover the file's (tag) order.
    std::vector<std::size_t> order(node_tags.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return node_tags[a] < node_tags[b]; });
    TetMesh mesh;
    mesh.rest_positions.resize(static_cast<Index>(order.size()), 3);
    std::vector<std::size_t> sorted_tags(order.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
        sorted_tags[i] = node_tags[order[i]];
        for (int k = 0; k < 3; ++k) {
            const double x = coords[3 * order[i] + static_cast<std::size_t>(k)];
            if (!std::isfinite(x))
                fail("{}: node {} (tag {}) has a non-finite coordinate ({}, {}, {})", source, i,
                     sorted_tags[i], coords[3 * order[i]], coords[3 * order[i] + 1],
                     coords[3 * order[i] + 2]);
            mesh.rest_positions(static_cast<Index>(i), k) = x * scale;
        }
    }

    std::vector<std::pair<std::size_t, std::array<int, 4>>> tets;  // (element tag, nodes)
    for (const GmshFile::Elements& block : file.elements) {
        if (block.type != kGmshTet4) {
            if (block.dim == 3)
                fail("{}: wrong cell type: {} (MSH type {}); only linear tetrahedra are supported",
                     source, block.name, block.type);
            continue;  // points, lines and surface elements are not part of the volume
        }
        if (block.node_tags.size() != 4 * block.tags.size())
            fail("{}: cannot read the Gmsh file: {} tetrahedra with {} node tags", source,
                 block.tags.size(), block.node_tags.size());
        const std::span<const std::size_t> element_tags(block.tags);
        const std::span<const std::size_t> element_nodes(block.node_tags);
        for (std::size_t e = 0; e < element_tags.size(); ++e) {
            std::array<int, 4> tet{};
            for (std::size_t a = 0; a < 4; ++a) {
                const std::size_t tag = element_nodes[4 * e + a];
                const auto it = std::lower_bound(sorted_tags.begin(), sorted_tags.end(), tag);
                if (it == sorted_tags.end() || *it != tag)
                    fail("{}: tetrahedron {} refers to node tag {}, which the file does not define",
                         source, element_tags[e], tag);
                tet[a] = static_cast<int>(it - sorted_tags.begin());
            }
            tets.emplace_back(element_tags[e], tet);
        }
    }
    std::sort(tets.begin(), tets.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    mesh.tets.resize(static_cast<Index>(tets.size()), 4);
    for (std::size_t t = 0; t < tets.size(); ++t)
        for (int a = 0; a < 4; ++a) mesh.tets(static_cast<Index>(t), a) = tets[t].second[a];
    return mesh;
}

void write_msh(const fs::path& path, const fs::path& temporary, const MatX3& positions,
               const MatX4i& tets, const MshWriteOptions& options) {
    const std::string source = path.string();
    const double version = options.version;
    if (version != 1.0 && version != 2.2 && version != 4.1)
        fail("{}: unsupported MSH version {} (use 1, 2.2 or 4.1)", source, version);
    // Gmsh would silently write MSH 2.2 instead: version 1 has no binary encoding.
    if (version == 1.0 && options.binary)
        fail("{}: MSH version 1 has no binary encoding (use version 2.2 or 4.1)", source);

    const Index nv = positions.rows();
    std::vector<std::size_t> tet_nodes;  // node tags: 1 + node index
    tet_nodes.reserve(static_cast<std::size_t>(tets.size()));
    std::vector<char> used(static_cast<std::size_t>(nv), 0);
    for (Index t = 0; t < tets.rows(); ++t)
        for (int a = 0; a < 4; ++a) {
            const int v = tets(t, a);
            if (v < 0 || v >= nv)
                fail("{}: tet {} refers to node {}, outside 0..{}", source, t, v, nv - 1);
            used[static_cast<std::size_t>(v)] = 1;
            tet_nodes.push_back(static_cast<std::size_t>(v) + 1);
        }
    // The MSH 1 and 2.2 writers (and readers) drop nodes used by no element.
    std::vector<std::size_t> point_nodes;
    if (version < 4.0)
        for (std::size_t v = 0; v < used.size(); ++v)
            if (!used[v]) point_nodes.push_back(v + 1);

    static_assert(MatX3::IsRowMajor, "the module takes coordinates row after row");
    const GmshModule& gmsh = module_for(source, "write");
    const std::unique_ptr<const char, decltype(gmsh.free_error)> error(
        gmsh.write(temporary.string().c_str(), positions.data(), static_cast<std::size_t>(nv),
                   tet_nodes.data(), static_cast<std::size_t>(tets.rows()), point_nodes.data(),
                   point_nodes.size(), version, options.binary ? 1 : 0),
        gmsh.free_error);
    if (error) fail("{}: cannot write the Gmsh file: {}", source, error.get());
}

#else

TetMesh read_msh(const fs::path& path, double /*scale*/) {
    fail("{}: cannot read .msh: bcid was built without Gmsh (BCID_WITH_GMSH=OFF)", path.string());
}

void write_msh(const fs::path& path, const fs::path& /*temporary*/, const MatX3& /*positions*/,
               const MatX4i& /*tets*/, const MshWriteOptions& /*options*/) {
    fail("{}: cannot write .msh: bcid was built without Gmsh (BCID_WITH_GMSH=OFF)", path.string());
}

#endif

}  // namespace bcid::mesh::io::detail
