// Tetrahedral meshes of a label in a label image, and of a closed surface (CGAL Mesh_3, GPL;
// built with BCID_WITH_CGAL).
#pragma once

#include <bcid/imaging/image3.hpp>
#include <bcid/mesh/surface_mesh.hpp>
#include <bcid/mesh/tet_mesh.hpp>

namespace bcid::imaging {

/// Size and quality of a tetrahedral mesh (CGAL Mesh_3's criteria). Lengths in metres; a zero
/// length is chosen from the others (see mesh_from_labels).
struct MeshingOptions {
    double cell_size = 0.0;          ///< upper bound on a tet's circumradius (m)
    double facet_size = 0.0;         ///< upper bound on a boundary facet's surface Delaunay ball (m)
    double facet_distance = 0.0;     ///< upper bound on a facet's distance to the surface (m)
    double facet_angle_deg = 25.0;   ///< lower bound on a boundary facet's angles (degrees)
    double radius_edge_ratio = 3.0;  ///< upper bound on a tet's circumradius over its shortest edge
    Index target_elements = 0;       ///< > 0: sizes scaled until the mesh has about this many tets
    bool optimise = true;            ///< perturb and exude slivers after refinement
};

/// What the mesher did.
struct MeshingReport {
    Index nodes = 0;
    Index tets = 0;
    double volume = 0.0;             ///< of the mesh (m^3)
    double min_dihedral_deg = 0.0;   ///< smallest dihedral angle of any tet
    double cell_size = 0.0;          ///< the cell size of the last attempt (m)
    int attempts = 0;                ///< meshings run (more than one with target_elements)
    bool target_missed = false;      ///< target_elements given and not met within 10 % at the last attempt
};

/// The voxels of `labels` equal to `label` as a tetrahedral mesh in world coordinates (m),
/// every tet positively oriented, no unused node. Defaults: cell_size from target_elements if
/// given, else 3 voxels; facet_size = cell_size; facet_distance = half the smallest spacing.
/// With target_elements the sizes are scaled by (tets / target)^(1/3) and meshed again until
/// the count is within 10 % (at most 4 attempts). Deterministic: the same input gives the same
/// mesh. Throws bcid::Error naming `what` if the label is absent, the image invalid or the
/// options out of range.
mesh::TetMesh mesh_from_labels(const Image3& labels, int label, const MeshingOptions& options,
                               const std::string& what, MeshingReport* report = nullptr);

/// The inside of a closed, consistently oriented triangle surface (m) as a tetrahedral mesh,
/// with the same options (defaults: cell_size from target_elements, else a twentieth of the
/// bounding box diagonal; facet_distance = a tenth of cell_size). Throws bcid::Error naming
/// `what` if the surface is not closed or the options are out of range.
mesh::TetMesh mesh_from_surface(const mesh::SurfaceMesh& surface, const MeshingOptions& options,
                                const std::string& what, MeshingReport* report = nullptr);

}  // namespace bcid::imaging
