// Selecting nodes by axis-aligned box, half-space or explicit ids (for fixed constraints).
#pragma once

#include <bcid/core/types.hpp>

#include <string>
#include <variant>
#include <vector>

namespace bcid::simulation {

/// Nodes inside [min, max] (m), widened by the tolerance.
struct BoxSelector {
    Vec3 min;
    Vec3 max;
};
/// Nodes on or behind the plane through `point` with outward `normal`: (x - point).n <= tol.
struct HalfSpaceSelector {
    Vec3 point;
    Vec3 normal;
};
/// Nodes by index.
struct NodeIdSelector {
    std::vector<Index> ids;
};
using NodeSelector = std::variant<BoxSelector, HalfSpaceSelector, NodeIdSelector>;

/// Sorted indices of the nodes of `positions` (#V x 3) that `selector` selects; `tolerance` (m)
/// widens boxes and half-spaces. Throws bcid::Error for an id out of range or a zero normal.
std::vector<Index> select_nodes(const NodeSelector& selector, const MatX3& positions,
                                double tolerance);

/// Short description of a selector for messages ("box [0 0 0]-[1 1 0]").
std::string describe(const NodeSelector& selector);

}  // namespace bcid::simulation
