// k-d tree over points through nanoflann's single-index adaptor (exact search, L2 distance).
#include <bcid/geometry/point_tree.hpp>

#include <nanoflann.hpp>

#include <algorithm>
#include <cstdint>

namespace bcid::geometry {

// Named, not anonymous: PointTree::Impl holds these (-Wsubobject-linkage in a unity build).
namespace point_tree_detail {

// nanoflann's dataset interface over the row-major (#P x 3) points.
struct Dataset {
    MatX3 points;
    [[nodiscard]] size_t kdtree_get_point_count() const {
        return static_cast<size_t>(points.rows());
    }
    [[nodiscard]] double kdtree_get_pt(size_t i, size_t k) const {
        return points(static_cast<Index>(i), static_cast<Index>(k));
    }
    template <typename Box>
    bool kdtree_get_bbox(Box& /*box*/) const {
        return false;  // let nanoflann compute it
    }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Dataset>,
                                                   Dataset, 3, std::uint32_t>;

}  // namespace point_tree_detail

struct PointTree::Impl {
    using Dataset = point_tree_detail::Dataset;
    using KdTree = point_tree_detail::KdTree;
    explicit Impl(const MatX3& points) : data{points}, tree(3, data, {kLeafSize}) {}
    static constexpr size_t kLeafSize = 10;
    Dataset data;  // before `tree`, which refers to it
    KdTree tree;
};

PointTree::PointTree(const MatX3& points) : m_impl(std::make_unique<Impl>(points)) {}
PointTree::~PointTree() = default;
PointTree::PointTree(PointTree&&) noexcept = default;
PointTree& PointTree::operator=(PointTree&&) noexcept = default;

std::vector<Index> PointTree::nearest(const Vec3& q, Index k) const {
    const size_t count = static_cast<size_t>(std::min<Index>(std::max<Index>(k, 0), size()));
    std::vector<std::uint32_t> found(count);
    std::vector<double> distances_sq(count);
    const size_t n =
        count == 0 ? 0 : m_impl->tree.knnSearch(q.data(), count, found.data(), distances_sq.data());
    return std::vector<Index>(found.begin(), found.begin() + static_cast<std::ptrdiff_t>(n));
}

Index PointTree::nearest(const Vec3& q) const {
    const std::vector<Index> found = nearest(q, 1);
    return found.empty() ? -1 : found.front();
}

Index PointTree::size() const {
    return m_impl->data.points.rows();
}

}  // namespace bcid::geometry
