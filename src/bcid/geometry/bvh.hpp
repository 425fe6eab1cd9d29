// Bounding-volume hierarchy over boxes: median-split build, refit, nearest-primitive traversal.
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/geometry/aabb.hpp>

#include <array>
#include <limits>
#include <utility>
#include <vector>

namespace bcid::geometry {

/// Binary tree of axis-aligned boxes over #P primitives, built once (median split of the box
/// centres along the widest axis) and refitted when the primitives move (same topology).
class Bvh {
public:
    /// Most primitives in one leaf.
    static constexpr int kLeafSize = 4;
    /// Depth limit of the traversal stack; a median split of 2^62 primitives stays below it.
    static constexpr int kMaxDepth = 64;

    /// A node, stored in pre-order: the left child follows its parent, the right is `right`.
    struct Node {
        Aabb box;       ///< box of every primitive below the node (m)
        int right = 0;  ///< index of the right child (internal nodes)
        int first = 0;  ///< first entry of the leaf in primitive order (leaves)
        int count = 0;  ///< number of primitives of a leaf; 0 for internal nodes
    };

    /// An empty tree (no primitives).
    Bvh() = default;
    /// Tree over the primitive boxes (#P); primitive p is identified by its index in `boxes`.
    explicit Bvh(const std::vector<Aabb>& boxes);

    /// Recomputes every node box from new primitive boxes (same #P), keeping the topology.
    void refit(const std::vector<Aabb>& boxes);

    /// Nearest-primitive search from q (m): calls visit(primitive, best_sq) for every primitive
    /// whose box is closer than best_sq (m^2), nearest boxes first; visit lowers best_sq when it
    /// finds a closer primitive. Returns the final best_sq. Exact as long as each box contains
    /// its primitive (a box distance is then a lower bound on the primitive distance).
    template <typename Visit>
    double nearest(const Vec3& q, Visit&& visit,
                   double best_sq = std::numeric_limits<double>::infinity()) const;

    /// Number of primitives #P.
    [[nodiscard]] Index num_primitives() const { return static_cast<Index>(m_order.size()); }
    /// The nodes, root first.
    [[nodiscard]] const std::vector<Node>& nodes() const { return m_nodes; }

private:
    int build(std::vector<int>& order, const std::vector<Vec3>& centers, int begin, int end,
              int depth);

    std::vector<Node> m_nodes;
    std::vector<int> m_order;        // primitives, grouped by leaf
    std::vector<Aabb> m_leaf_boxes;  // m_leaf_boxes[k] is the box of primitive m_order[k]
};

template <typename Visit>
double Bvh::nearest(const Vec3& q, Visit&& visit, double best_sq) const {
    if (m_nodes.empty()) return best_sq;
    std::array<std::pair<int, double>, kMaxDepth + 1> stack;
    int top = 0;
    stack[top++] = {0, squared_distance(m_nodes[0].box, q)};
    while (top > 0) {
        const auto [index, lower_sq] = stack[--top];
        if (lower_sq >= best_sq) continue;
        const Node& node = m_nodes[static_cast<size_t>(index)];
        if (node.count > 0) {
            for (int k = node.first; k < node.first + node.count; ++k)
                if (squared_distance(m_leaf_boxes[static_cast<size_t>(k)], q) < best_sq)
                    visit(static_cast<Index>(m_order[static_cast<size_t>(k)]), best_sq);
            continue;
        }
        int near = index + 1, far = node.right;
        double near_sq = squared_distance(m_nodes[static_cast<size_t>(near)].box, q);
        double far_sq = squared_distance(m_nodes[static_cast<size_t>(far)].box, q);
        if (far_sq < near_sq) {
            std::swap(near, far);
            std::swap(near_sq, far_sq);
        }
        // The nearer child goes on top, so it is searched first and tightens best_sq early.
        if (far_sq < best_sq) stack[top++] = {far, far_sq};
        if (near_sq < best_sq) stack[top++] = {near, near_sq};
    }
    return best_sq;
}

}  // namespace bcid::geometry
