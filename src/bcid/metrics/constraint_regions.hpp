// The true constraint nodes split into regions: connected patches over the edges of the
// boundary surface or of the mesh, one kind of constraint each (a clamped end, an indenter's
// contact).
#pragma once

#include <bcid/core/types.hpp>

#include <vector>

namespace bcid::metrics {

/// One region of constraint nodes.
struct ConstraintRegion {
    std::vector<Index> nodes;  ///< mesh node indices, ascending
    int kind = 0;              ///< the nodes' constraint kind (constraint_kind); 0 without kinds
};

/// Regions of `nodes` (indices into a mesh of `num_nodes` nodes): two of them are in one region
/// when a path of surface edges (edges of `faces`, #F x 3) joins them through nodes of the set
/// only, and, when `kinds` (#V, e.g. 1 fixed, 2 contact) is given, all of the path's nodes have
/// the same kind; with `kinds` empty, kinds are not compared. A node on no face is a region of
/// its own. Regions are ordered by their smallest node. Throws bcid::Error for an index out of
/// range or `kinds` of another length than num_nodes.
std::vector<ConstraintRegion> constraint_regions(const MatX3i& faces, Index num_nodes,
                                                 const std::vector<Index>& nodes,
                                                 const VecXi& kinds = {});

/// The same over the edges of the tetrahedra (#T x 4) instead of the surface's: a support that
/// holds interior nodes as well (a clamped half-space) is one region with them, so that its
/// resultant is the whole support's reaction. Over a mesh's surface nodes alone the regions are
/// those of its boundary faces but where a tetrahedron's edge joins two nodes the surface does
/// not (a tetrahedron spanning a thin part).
std::vector<ConstraintRegion> constraint_regions(const MatX4i& tets, Index num_nodes,
                                                 const std::vector<Index>& nodes,
                                                 const VecXi& kinds = {});

}  // namespace bcid::metrics
