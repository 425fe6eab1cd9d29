// Nearest-neighbour queries on a fixed point set: a k-d tree (nanoflann), built once, hidden
// behind a private implementation so that this header includes only Eigen.
#pragma once

#include <bcid/core/types.hpp>

#include <memory>
#include <vector>

namespace bcid::geometry {

/// k-d tree over a copy of #P points; building costs O(#P log #P), a query O(k log #P).
/// Not copyable, movable (a moved-from tree may only be destroyed or assigned); queries are
/// const and may run in parallel.
class PointTree {
public:
    /// Tree over points (#P x 3, m; finite), copied.
    explicit PointTree(const MatX3& points);
    ~PointTree();
    PointTree(PointTree&&) noexcept;
    PointTree& operator=(PointTree&&) noexcept;
    PointTree(const PointTree&) = delete;
    PointTree& operator=(const PointTree&) = delete;

    /// Indices of the min(k, #P) points nearest to q (m), nearest first.
    [[nodiscard]] std::vector<Index> nearest(const Vec3& q, Index k) const;
    /// Index of the point nearest to q (m); -1 if the tree has no points.
    [[nodiscard]] Index nearest(const Vec3& q) const;
    /// Number of points #P.
    [[nodiscard]] Index size() const;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace bcid::geometry
