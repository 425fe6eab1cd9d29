// C interface of the Gmsh module libbcid_gmsh.so, which bcid loads on first .msh use.
//
// Gmsh pulls about 90 shared libraries (OpenCASCADE, ...) whose loading costs more than half of
// the tool's start-up, so only this module links it. The interface is plain C so that no C++
// object or exception crosses the dlopen boundary; the module only moves data in and out of the
// Gmsh SDK, and everything bcid decides (node order, cell checks, messages) stays in the library.
#pragma once

#include <cstddef>

namespace bcid::mesh::io::detail {
/// Version of this interface; the loader refuses a module that reports another one.
inline constexpr int kGmshModuleAbi = 1;
}  // namespace bcid::mesh::io::detail

// The module builds with hidden visibility; only these functions are its interface.
#define BCID_GMSH_API [[gnu::visibility("default")]]

extern "C" {

/// One element type of a .msh file as Gmsh lists it: its elements and their node tags.
struct BcidGmshElements {
    int type;                      ///< MSH element type (4: linear tet)
    int dim;                       ///< topological dimension of the type
    const char* name;              ///< Gmsh's name of the type ("Tetrahedron 4")
    std::size_t count;             ///< number of elements
    const std::size_t* tags;       ///< (count) element tags
    std::size_t num_node_tags;     ///< length of `node_tags` (count times nodes per element)
    const std::size_t* node_tags;  ///< node tags of the elements, element after element
};

/// A .msh file read by Gmsh, or the message of Gmsh's error (`error` non-null, rest empty).
struct BcidGmshMesh {
    const char* error;                 ///< null on success, else Gmsh's message
    std::size_t num_nodes;             ///< number of nodes
    const std::size_t* node_tags;      ///< (num_nodes) node tags, in Gmsh's (entity) order
    const double* coords;              ///< (num_nodes x 3) coordinates, row after row
    std::size_t num_types;             ///< number of element types
    const BcidGmshElements* elements;  ///< (num_types) elements grouped by type
    void* owner;                       ///< the module's storage; freed by bcid_gmsh_free_mesh
};

/// kGmshModuleAbi of the module.
BCID_GMSH_API int bcid_gmsh_abi(void);

/// Reads the .msh file `path` in one Gmsh session; never null, free it with bcid_gmsh_free_mesh.
BCID_GMSH_API const BcidGmshMesh* bcid_gmsh_read(const char* path);

/// Frees the result of bcid_gmsh_read (null is allowed).
BCID_GMSH_API void bcid_gmsh_free_mesh(const BcidGmshMesh* mesh);

/// Writes `num_nodes` nodes (tags 1.., `coords` row after row) and `num_tets` linear tets (tags
/// 1.., `tet_nodes` 4 node tags each) to `path` as MSH `version`, binary if `binary` != 0; with
/// `num_points` one-node point elements (tags after the tets, `point_nodes` their node tags) in
/// a separate entity. Returns null on success, else Gmsh's message (free with
/// bcid_gmsh_free_error).
BCID_GMSH_API const char* bcid_gmsh_write(const char* path, const double* coords,
                                          std::size_t num_nodes, const std::size_t* tet_nodes,
                                          std::size_t num_tets, const std::size_t* point_nodes,
                                          std::size_t num_points, double version, int binary);

/// Frees a message returned by bcid_gmsh_write (null is allowed).
BCID_GMSH_API void bcid_gmsh_free_error(const char* error);

}  // extern "C"
