// The Gmsh module libbcid_gmsh.so: reading and writing .msh through the Gmsh SDK, one guarded
// Gmsh session per call, behind the C interface of gmsh_module.hpp.
#include "gmsh_module.hpp"

#include <gmsh.h>

#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace {

// Gmsh holds one process-wide model and context, so calls are serialised. Each call gets a
// fresh initialize/finalize: after an error has thrown out of a reader, Gmsh stays "busy" and
// silently refuses to open further files until it is finalized.
std::mutex& gmsh_mutex() {
    static std::mutex mutex;
    return mutex;
}

// Runs `body` between gmsh::initialize and gmsh::finalize; returns "" or the message of whatever
// was thrown (std::string in Gmsh 4.8). Nothing escapes: exceptions must not cross the C interface.
template <typename Body>
std::string run_session(Body&& body) noexcept {
    try {
        const std::lock_guard<std::mutex> lock(gmsh_mutex());
        std::string message;
        try {
            gmsh::initialize(0, nullptr, false);
            gmsh::option::setNumber("General.Terminal", 0);
            gmsh::option::setNumber("General.AbortOnError", 2);  // errors throw, nothing exits
            body();
        } catch (const std::string& what) {
            message = what;
        } catch (const std::exception& e) {
            message = e.what();
        } catch (...) {
            try {
                gmsh::logger::getLastError(message);
            } catch (...) {
            }
            if (message.empty()) message = "unknown Gmsh error";
        }
        try {
            gmsh::finalize();
        } catch (...) {  // Gmsh is reinitialised on the next call
        }
        return message;
    } catch (const std::exception& e) {  // out of memory while handling the message
        return e.what();
    }
}

// Storage behind a BcidGmshMesh.
struct ReadResult {
    BcidGmshMesh mesh{};
    std::string error;
    std::vector<std::size_t> node_tags;
    std::vector<double> coords;
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> element_tags;
    std::vector<std::vector<std::size_t>> element_nodes;
    std::vector<std::string> type_names;
    std::vector<int> type_dims;
    std::vector<BcidGmshElements> elements;
};

void read_file(const std::string& path, ReadResult& r) {
    gmsh::open(path);
    std::vector<double> parametric;
    gmsh::model::mesh::getNodes(r.node_tags, r.coords, parametric, -1, -1, false, false);
    gmsh::model::mesh::getElements(r.types, r.element_tags, r.element_nodes);
    for (const int type : r.types) {
        std::string name;
        int dim = 0, order = 0, num_nodes = 0, num_primary = 0;
        std::vector<double> local;
        gmsh::model::mesh::getElementProperties(type, name, dim, order, num_nodes, local,
                                                num_primary);
        r.type_names.push_back(name);
        r.type_dims.push_back(dim);
    }
}

// Points the C view of `r` at its storage (or at its error only).
void fill_view(ReadResult& r) {
    r.mesh.owner = &r;
    if (r.error.empty() && r.coords.size() != 3 * r.node_tags.size())
        r.error = "Gmsh returned " + std::to_string(r.coords.size()) + " coordinates for " +
                  std::to_string(r.node_tags.size()) + " nodes";
    if (!r.error.empty()) {
        r.mesh.error = r.error.c_str();
        return;
    }
    for (std::size_t t = 0; t < r.types.size(); ++t)
        r.elements.push_back({r.types[t], r.type_dims[t], r.type_names[t].c_str(),
                              r.element_tags[t].size(), r.element_tags[t].data(),
                              r.element_nodes[t].size(), r.element_nodes[t].data()});
    r.mesh.num_nodes = r.node_tags.size();
    r.mesh.node_tags = r.node_tags.data();
    r.mesh.coords = r.coords.data();
    r.mesh.num_types = r.elements.size();
    r.mesh.elements = r.elements.data();
}

// Out-of-memory results that need no allocation (never freed).
constexpr const char* kOutOfMemory = "out of memory";
const BcidGmshMesh kOutOfMemoryMesh{kOutOfMemory, 0, nullptr, nullptr, 0, nullptr, nullptr};

constexpr int kGmshTet4 = 4;    // MSH element type of the 4-node tetrahedron
constexpr int kGmshPoint = 15;  // MSH element type of the 1-node point

const char* copy_message(const std::string& message) {
    char* copy = static_cast<char*>(std::malloc(message.size() + 1));
    if (copy == nullptr) return kOutOfMemory;
    std::memcpy(copy, message.c_str(), message.size() + 1);
    return copy;
}

std::string write_file(const char* path, const double* coords, std::size_t num_nodes,
                       const std::size_t* tet_nodes, std::size_t num_tets,
                       const std::size_t* point_nodes, std::size_t num_points, double version,
                       bool binary) {
    std::vector<std::size_t> node_tags(num_nodes);
    for (std::size_t v = 0; v < num_nodes; ++v) node_tags[v] = v + 1;
    const std::vector<double> node_coords(coords, coords + 3 * num_nodes);
    std::vector<std::size_t> tet_tags(num_tets);
    for (std::size_t t = 0; t < num_tets; ++t) tet_tags[t] = t + 1;
    const std::vector<std::size_t> tets(tet_nodes, tet_nodes + 4 * num_tets);
    std::vector<std::size_t> point_tags(num_points);
    for (std::size_t p = 0; p < num_points; ++p) point_tags[p] = num_tets + p + 1;
    const std::vector<std::size_t> points(point_nodes, point_nodes + num_points);
    const std::string file(path);
    return run_session([&] {
        gmsh::model::add("bcid");
        const int volume = gmsh::model::addDiscreteEntity(3);
        gmsh::model::mesh::addNodes(3, volume, node_tags, node_coords);
        gmsh::model::mesh::addElements(3, volume, {kGmshTet4}, {tet_tags}, {tets});
        if (!point_tags.empty()) {
            const int entity = gmsh::model::addDiscreteEntity(0);
            gmsh::model::mesh::addElements(0, entity, {kGmshPoint}, {point_tags}, {points});
        }
        gmsh::option::setNumber("Mesh.MshFileVersion", version);
        gmsh::option::setNumber("Mesh.Binary", binary ? 1 : 0);
        gmsh::write(file);
    });
}

}  // namespace

extern "C" {

int bcid_gmsh_abi(void) {
    return bcid::mesh::io::detail::kGmshModuleAbi;
}

const BcidGmshMesh* bcid_gmsh_read(const char* path) {
    try {
        auto result = std::make_unique<ReadResult>();
        const std::string file(path);
        ReadResult& r = *result;
        r.error = run_session([&] { read_file(file, r); });
        fill_view(r);
        return &result.release()->mesh;
    } catch (...) {
        return &kOutOfMemoryMesh;
    }
}

void bcid_gmsh_free_mesh(const BcidGmshMesh* mesh) {
    if (mesh != nullptr) delete static_cast<ReadResult*>(mesh->owner);
}

const char* bcid_gmsh_write(const char* path, const double* coords, std::size_t num_nodes,
                            const std::size_t* tet_nodes, std::size_t num_tets,
                            const std::size_t* point_nodes, std::size_t num_points, double version,
                            int binary) {
    try {
        const std::string message = write_file(path, coords, num_nodes, tet_nodes, num_tets,
                                               point_nodes, num_points, version, binary != 0);
        return message.empty() ? nullptr : copy_message(message);
    } catch (...) {
        return kOutOfMemory;
    }
}

void bcid_gmsh_free_error(const char* error) {
    if (error != kOutOfMemory) std::free(const_cast<char*>(error));  // NOLINT: from malloc
}

}  // extern "C"
