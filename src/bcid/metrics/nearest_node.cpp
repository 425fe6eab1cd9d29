// Nearest target node within a distance, through a k-d tree over the targets.
#include <bcid/metrics/nearest_node.hpp>

#include <bcid/core/error.hpp>
#include <bcid/geometry/point_tree.hpp>

namespace bcid::metrics {

std::vector<Index> nearest_nodes_within(const MatX3& positions, const std::vector<Index>& targets,
                                        double distance) {
    if (!(distance >= 0.0)) fail("distance {} m is negative", distance);
    MatX3 target_positions(static_cast<Index>(targets.size()), 3);
    for (size_t k = 0; k < targets.size(); ++k) {
        const Index t = targets[k];
        if (t < 0 || t >= positions.rows())
            fail("node {} is outside 0..{}", t, positions.rows() - 1);
        target_positions.row(static_cast<Index>(k)) = positions.row(t);
    }
    std::vector<Index> out(static_cast<size_t>(positions.rows()), -1);
    if (targets.empty()) return out;
    const geometry::PointTree tree(target_positions);
    const double d2 = distance * distance;
    for (Index i = 0; i < positions.rows(); ++i) {
        const Vec3 x = positions.row(i);
        const Index k = tree.nearest(x);
        if ((target_positions.row(k) - positions.row(i)).squaredNorm() <= d2)
            out[static_cast<size_t>(i)] = targets[static_cast<size_t>(k)];
    }
    return out;
}

}  // namespace bcid::metrics
