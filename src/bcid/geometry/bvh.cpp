// Bounding-volume hierarchy: build by median split, bottom-up refit.
#include <bcid/geometry/bvh.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>
#include <numeric>

namespace bcid::geometry {

Bvh::Bvh(const std::vector<Aabb>& boxes) {
    if (boxes.empty()) return;
    if (boxes.size() > static_cast<size_t>(std::numeric_limits<int>::max() / 2))
        fail("bvh: {} boxes exceed the int index range", boxes.size());
    std::vector<Vec3> centers(boxes.size());
    for (size_t p = 0; p < boxes.size(); ++p) {
        if (boxes[p].empty()) fail("bvh: box {} is empty", p);
        centers[p] = boxes[p].center();
    }
    m_order.resize(boxes.size());
    std::iota(m_order.begin(), m_order.end(), 0);
    m_nodes.reserve(2 * boxes.size() / kLeafSize + 2);
    build(m_order, centers, 0, static_cast<int>(boxes.size()), 0);
    refit(boxes);
}

int Bvh::build(std::vector<int>& order, const std::vector<Vec3>& centers, int begin, int end,
               int depth) {
    BCID_ASSERT(depth < kMaxDepth, "bvh deeper than its traversal stack");
    const int index = static_cast<int>(m_nodes.size());
    m_nodes.emplace_back();
    if (end - begin <= kLeafSize) {
        m_nodes[static_cast<size_t>(index)].first = begin;
        m_nodes[static_cast<size_t>(index)].count = end - begin;
        return index;
    }
    Aabb spread;
    for (int k = begin; k < end; ++k)
        spread.expand(centers[static_cast<size_t>(order[static_cast<size_t>(k)])]);
    int axis = 0;
    (spread.upper - spread.lower).maxCoeff(&axis);
    const int mid = begin + (end - begin) / 2;
    // Ties broken by primitive index, so that the tree does not depend on the sort algorithm.
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&](int a, int b) {
                         const double ca = centers[static_cast<size_t>(a)][axis];
                         const double cb = centers[static_cast<size_t>(b)][axis];
                         return ca != cb ? ca < cb : a < b;
                     });
    build(order, centers, begin, mid, depth + 1);
    const int right = build(order, centers, mid, end, depth + 1);
    m_nodes[static_cast<size_t>(index)].right = right;
    return index;
}

void Bvh::refit(const std::vector<Aabb>& boxes) {
    if (boxes.size() != m_order.size())
        fail("bvh refit: {} boxes given for a tree over {} primitives", boxes.size(),
             m_order.size());
    m_leaf_boxes.resize(m_order.size());
    for (size_t k = 0; k < m_order.size(); ++k)
        m_leaf_boxes[k] = boxes[static_cast<size_t>(m_order[k])];
    // Children come after their parent in pre-order, so one backward sweep suffices.
    for (size_t i = m_nodes.size(); i-- > 0;) {
        Node& node = m_nodes[i];
        node.box = Aabb{};
        if (node.count > 0) {
            for (int k = node.first; k < node.first + node.count; ++k)
                node.box.expand(m_leaf_boxes[static_cast<size_t>(k)]);
        } else {
            node.box.expand(m_nodes[i + 1].box);
            node.box.expand(m_nodes[static_cast<size_t>(node.right)].box);
        }
    }
}

}  // namespace bcid::geometry
