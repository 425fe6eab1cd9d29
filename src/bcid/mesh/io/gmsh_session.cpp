// Reading and writing .msh through the Gmsh SDK, one guarded Gmsh session per call.
#include "gmsh_session.hpp"

#include <bcid/config.hpp>
#include <bcid/core/error.hpp>

#if BCID_WITH_GMSH
#include <gmsh.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <mutex>
#include <numeric>
#include <string>
#include <vector>
#endif

namespace bcid::mesh::io::detail {

namespace fs = std::filesystem;

#if BCID_WITH_GMSH

namespace {

// Gmsh holds one process-wide model and context, so calls are serialised. Each call gets a
// fresh initialize/finalize: after an error has thrown out of a reader, Gmsh stays "busy" and
// silently refuses to open further files until it is finalized.
std::mutex& gmsh_mutex() {
    static std::mutex mutex;
    return mutex;
}

class GmshSession {
public:
    explicit GmshSession(std::string source) : m_lock(gmsh_mutex()), m_source(std::move(source)) {
        gmsh::initialize(0, nullptr, false);
        gmsh::option::setNumber("General.Terminal", 0);
        gmsh::option::setNumber("General.AbortOnError", 2);  // errors throw, nothing exits
    }
    ~GmshSession() {
        try {
            gmsh::finalize();
        } catch (...) {  // a destructor must not throw; Gmsh is reinitialised on the next call
        }
    }
    GmshSession(const GmshSession&) = delete;
    GmshSession& operator=(const GmshSession&) = delete;

    // Runs `body`, turning whatever Gmsh throws (std::string in Gmsh 4.8) into bcid::Error.
    template <typename Body>
    void run(const char* what, Body&& body) const {
        try {
            body();
        } catch (const Error&) {
            throw;
        } catch (const std::string& message) {
            fail("{}: {}: {}", m_source, what, message);
        } catch (const std::exception& e) {
            fail("{}: {}: {}", m_source, what, e.what());
        } catch (...) {
            std::string last;
            try {
                gmsh::logger::getLastError(last);
            } catch (...) {
            }
            fail("{}: {}: {}", m_source, what, last.empty() ? "unknown Gmsh error" : last);
        }
    }

private:
    std::unique_lock<std::mutex> m_lock;
    std::string m_source;
};

constexpr int kGmshTet4 = 4;    // MSH element type of the 4-node tetrahedron
constexpr int kGmshPoint = 15;  // MSH element type of the 1-node point

}  // namespace

TetMesh read_msh(const fs::path& path, double scale) {
    const std::string source = path.string();
    GmshSession session(source);
    std::vector<std::size_t> node_tags;
    std::vector<double> coords;
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> element_tags;
    std::vector<std::vector<std::size_t>> element_nodes;
    std::vector<std::string> type_names;
    std::vector<int> type_dims;
    session.run("cannot read the Gmsh file", [&] {
        gmsh::open(source);
        std::vector<double> parametric;
        gmsh::model::mesh::getNodes(node_tags, coords, parametric, -1, -1, false, false);
        gmsh::model::mesh::getElements(types, element_tags, element_nodes);
        for (const int type : types) {
            std::string name;
            int dim = 0, order = 0, num_nodes = 0, num_primary = 0;
            std::vector<double> local;
            gmsh::model::mesh::getElementProperties(type, name, dim, order, num_nodes, local,
                                                    num_primary);
            type_names.push_back(name);
            type_dims.push_back(dim);
        }
    });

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
    for (std::size_t t = 0; t < types.size(); ++t) {
        if (types[t] != kGmshTet4) {
            if (type_dims[t] == 3)
                fail("{}: wrong cell type: {} (MSH type {}); only linear tetrahedra are supported",
                     source, type_names[t], types[t]);
            continue;  // points, lines and surface elements are not part of the volume
        }
        for (std::size_t e = 0; e < element_tags[t].size(); ++e) {
            std::array<int, 4> tet{};
            for (std::size_t a = 0; a < 4; ++a) {
                const std::size_t tag = element_nodes[t][4 * e + a];
                const auto it = std::lower_bound(sorted_tags.begin(), sorted_tags.end(), tag);
                if (it == sorted_tags.end() || *it != tag)
                    fail("{}: tetrahedron {} refers to node tag {}, which the file does not define",
                         source, element_tags[t][e], tag);
                tet[a] = static_cast<int>(it - sorted_tags.begin());
            }
            tets.emplace_back(element_tags[t][e], tet);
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
    std::vector<std::size_t> node_tags(static_cast<std::size_t>(nv));
    std::iota(node_tags.begin(), node_tags.end(), std::size_t{1});
    std::vector<double> coords(positions.data(), positions.data() + positions.size());
    std::vector<std::size_t> tet_tags(static_cast<std::size_t>(tets.rows()));
    std::iota(tet_tags.begin(), tet_tags.end(), std::size_t{1});
    std::vector<std::size_t> tet_nodes;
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
    std::vector<std::size_t> point_tags;
    std::vector<std::size_t> point_nodes;
    if (version < 4.0)
        for (std::size_t v = 0; v < used.size(); ++v)
            if (!used[v]) {
                point_tags.push_back(tet_tags.size() + point_tags.size() + 1);
                point_nodes.push_back(v + 1);
            }

    GmshSession session(source);
    session.run("cannot write the Gmsh file", [&] {
        gmsh::model::add("bcid");
        const int volume = gmsh::model::addDiscreteEntity(3);
        gmsh::model::mesh::addNodes(3, volume, node_tags, coords);
        gmsh::model::mesh::addElements(3, volume, {kGmshTet4}, {tet_tags}, {tet_nodes});
        if (!point_tags.empty()) {
            const int points = gmsh::model::addDiscreteEntity(0);
            gmsh::model::mesh::addElements(0, points, {kGmshPoint}, {point_tags}, {point_nodes});
        }
        gmsh::option::setNumber("Mesh.MshFileVersion", version);
        gmsh::option::setNumber("Mesh.Binary", options.binary ? 1 : 0);
        gmsh::write(temporary.string());
    });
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
