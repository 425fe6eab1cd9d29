// Repair of imperfect triangle surfaces (registration targets as users bring them): merge
// coincident vertices, drop degenerate and duplicated triangles, orient each connected
// component consistently, and report what was done and what is left (holes, non-manifold edges).
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/mesh/surface_mesh.hpp>

#include <string>
#include <vector>

namespace bcid::mesh {

/// Tolerances of repair_surface, relative to the input so that they do not depend on units.
struct RepairOptions {
    /// Vertices closer than this fraction of the bounding-box diagonal of the used vertices are
    /// merged (1e-9: only copies that differ by rounding, e.g. STL corners or a soup's corners
    /// written in single precision would need ~1e-7). 0 merges exactly coincident vertices only.
    double merge_tolerance = 1e-9;
    /// A triangle whose area (m^2) is at most this fraction of its longest edge squared has zero
    /// area; the criterion of geometry::is_degenerate_triangle, so that the repaired surface is
    /// accepted by geometry::PnSurface.
    double degenerate_area_ratio = 1e-12;
};

/// What repair_surface did and what it left as it is (counts of the repaired surface unless
/// said otherwise).
struct SurfaceRepairReport {
    Index input_vertices = 0;   ///< #V of the input
    Index input_triangles = 0;  ///< #F of the input
    Index merged_vertices = 0;  ///< input vertices merged into an earlier coincident one
    Index unused_vertices = 0;  ///< input vertices (not merged) used by no kept triangle, dropped
    Index degenerate_triangles = 0;  ///< removed: a repeated vertex (after merging) or zero area
    Index duplicate_triangles =
        0;                        ///< removed: the vertex set of an earlier triangle, in any order
    Index flipped_triangles = 0;  ///< kept triangles whose orientation was reversed
    Index components = 0;         ///< components connected across manifold edges
    Index closed_components = 0;  ///< components that are closed (see SurfaceComponent)
    Index boundary_edges = 0;     ///< edges of one triangle only (holes, the rim of a partial view)
    Index non_manifold_edges = 0;  ///< edges of three or more triangles, kept as they are
    /// Manifold edges whose two triangles stay inconsistently oriented: the component is not
    /// orientable (a Moebius strip), no choice of flips fixes them.
    Index orientation_conflicts = 0;
    bool closed = false;  ///< at least one triangle and every component closed
};

/// One connected component of the repaired surface.
struct SurfaceComponent {
    Index faces = 0;  ///< its triangles
    /// True if each edge of its triangles is shared by exactly two of them, with opposite
    /// orientations (edges shared with other components, such as the edge of a fin, do not count).
    bool closed = false;
    double volume = 0.0;  ///< enclosed volume (m^3, > 0: oriented outward) if closed, else 0
};

/// The repaired surface and how its vertices and triangles relate to the input.
struct SurfaceRepair {
    SurfaceMesh surface;         ///< positions (#V' x 3, m), faces (#F' x 3)
    SurfaceRepairReport report;  ///< counts of what was done
    VecXi vertex_map;            ///< (#V) each input vertex's index in `surface`, -1 if dropped
    VecXi source_face;           ///< (#F') the input triangle of each output triangle
    VecXi face_component;        ///< (#F') the component of each output triangle
    std::vector<SurfaceComponent> components;  ///< (#components) in order of their first triangle
};

/// Repairs `input` (positions finite, indices in range): merges vertices closer than the
/// tolerance, removes degenerate and duplicated triangles (the first copy is kept), and makes
/// the orientation consistent in each component by propagation across manifold edges (never
/// across a non-manifold edge). A closed component is then oriented outward (positive volume);
/// an open one keeps the orientation of the majority of its input triangles (ties: that of its
/// first triangle), since the side an open surface faces is not determined by the surface alone.
/// Kept vertices keep their relative order (indices unchanged if none is merged or dropped);
/// triangles keep their input order. Holes and non-manifold edges are reported, not changed.
SurfaceRepair repair_surface(const SurfaceMesh& input, const RepairOptions& options = {});

/// One line saying what was repaired and what is left open or non-manifold (for a warning);
/// empty when nothing was changed and the surface is closed, manifold and orientable.
std::string describe(const SurfaceRepairReport& report);

}  // namespace bcid::mesh
