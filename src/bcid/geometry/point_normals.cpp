// Point-cloud normals: k-NN PCA, Kruskal minimum spanning tree on 1 - |n_i . n_j|, breadth-first
// sign propagation along it (Hoppe et al. 1992, sec. 3.3), per-component global signs.
#include <bcid/geometry/point_normals.hpp>

#include <bcid/core/error.hpp>
#include <bcid/geometry/point_tree.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <queue>
#include <tuple>

namespace bcid::geometry {

namespace {

// The k nearest other points of each point (a coincident copy may stand for the point itself).
std::vector<std::vector<Index>> neighbour_lists(const MatX3& points, Index k) {
    const PointTree tree(points);
    std::vector<std::vector<Index>> lists(static_cast<size_t>(points.rows()));
    for (Index i = 0; i < points.rows(); ++i) {
        std::vector<Index> found = tree.nearest(points.row(i).transpose(), k + 1);
        const auto self = std::find(found.begin(), found.end(), i);
        found.erase(self != found.end() ? self : found.end() - 1);
        lists[static_cast<size_t>(i)] = std::move(found);
    }
    return lists;
}

// Unit normal of the least-squares plane through point i and its neighbours: the eigenvector of
// their covariance with the smallest eigenvalue.
Vec3 pca_normal(const MatX3& points, Index i, const std::vector<Index>& neighbours) {
    Vec3 mean = points.row(i).transpose();
    for (const Index j : neighbours) mean += points.row(j).transpose();
    mean /= static_cast<double>(neighbours.size() + 1);
    Mat3 covariance =
        (points.row(i).transpose() - mean) * (points.row(i).transpose() - mean).transpose();
    for (const Index j : neighbours) {
        const Vec3 d = points.row(j).transpose() - mean;
        covariance += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Mat3> eigen(covariance);
    return eigen.eigenvectors().col(0).normalized();  // eigenvalues in increasing order
}

struct UnionFind {
    explicit UnionFind(Index n) : parent(static_cast<size_t>(n)) {
        std::iota(parent.begin(), parent.end(), Index{0});
    }
    Index find(Index x) {
        while (parent[static_cast<size_t>(x)] != x)
            x = parent[static_cast<size_t>(x)] =
                parent[static_cast<size_t>(parent[static_cast<size_t>(x)])];
        return x;
    }
    bool unite(Index a, Index b) {
        a = find(a);
        b = find(b);
        if (a == b) return false;
        parent[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
        return true;
    }
    std::vector<Index> parent;
};

// PCA normals made consistent along the minimum spanning forest of the symmetric k-NN graph;
// the first point of each component keeps its PCA sign.
PointNormals consistent_normals(const MatX3& points, const PointNormalOptions& options) {
    const Index n = points.rows();
    if (n < 3) fail("normal estimation needs at least 3 points, got {}", n);
    BCID_ASSERT(points.allFinite(), "estimate_normals: non-finite point");
    const Index k = std::clamp<Index>(options.neighbours, 2, n - 1);
    const std::vector<std::vector<Index>> lists = neighbour_lists(points, k);
    PointNormals result;
    result.normals.resize(n, 3);
    for (Index i = 0; i < n; ++i)
        result.normals.row(i) = pca_normal(points, i, lists[static_cast<size_t>(i)]).transpose();

    // Kruskal on the undirected edges, cheapest (most parallel normals) first.
    std::vector<std::tuple<double, Index, Index>> edges;
    edges.reserve(static_cast<size_t>(n * k));
    for (Index i = 0; i < n; ++i)
        for (const Index j : lists[static_cast<size_t>(i)]) {
            const Index a = std::min(i, j), b = std::max(i, j);
            edges.emplace_back(1.0 - std::abs(result.normals.row(a).dot(result.normals.row(b))), a,
                               b);
        }
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    UnionFind sets(n);
    std::vector<std::vector<Index>> tree(static_cast<size_t>(n));
    for (const auto& [weight, a, b] : edges)
        if (sets.unite(a, b)) {
            tree[static_cast<size_t>(a)].push_back(b);
            tree[static_cast<size_t>(b)].push_back(a);
        }

    // Breadth-first along the tree: a child takes the side of its parent.
    result.component = VecXi::Constant(n, -1);
    std::queue<Index> queue;
    for (Index root = 0; root < n; ++root) {
        if (result.component[root] >= 0) continue;
        const int c = static_cast<int>(result.components++);
        result.component[root] = c;
        queue.push(root);
        while (!queue.empty()) {
            const Index p = queue.front();
            queue.pop();
            for (const Index q : tree[static_cast<size_t>(p)]) {
                if (result.component[q] >= 0) continue;
                result.component[q] = c;
                if (result.normals.row(p).dot(result.normals.row(q)) < 0.0)
                    result.normals.row(q) *= -1.0;
                queue.push(q);
            }
        }
    }
    return result;
}

void apply_signs(PointNormals& result, const std::vector<int>& signs) {
    for (Index i = 0; i < result.normals.rows(); ++i)
        result.normals.row(i) *= signs[static_cast<size_t>(result.component[i])];
}

// +1 or -1 per component from summed votes (ties +1).
std::vector<int> signs_of(const std::vector<double>& votes) {
    std::vector<int> signs(votes.size());
    std::transform(votes.begin(), votes.end(), signs.begin(),
                   [](double v) { return v < 0.0 ? -1 : 1; });
    return signs;
}

// Sign per component of the majority of sign(dot(i)) over its points (ties +1).
template <typename Dot>
std::vector<int> majority_signs(const VecXi& component, Index components, const Dot& dot) {
    std::vector<double> votes(static_cast<size_t>(components), 0.0);
    for (Index i = 0; i < component.size(); ++i) {
        const double d = dot(i);
        votes[static_cast<size_t>(component[i])] += (d > 0.0) - (d < 0.0);
    }
    return signs_of(votes);
}

// Signs from the extreme points of each component in the 26 directions of a 3x3x3 stencil.
std::vector<int> outward_signs(const MatX3& points, const PointNormals& result) {
    std::vector<Vec3> directions;
    for (int x = -1; x <= 1; ++x)
        for (int y = -1; y <= 1; ++y)
            for (int z = -1; z <= 1; ++z)
                if (x != 0 || y != 0 || z != 0) directions.push_back(Vec3(x, y, z).normalized());
    const size_t nc = static_cast<size_t>(result.components);
    std::vector<Index> extreme(nc * directions.size(), -1);
    for (Index i = 0; i < points.rows(); ++i) {
        const size_t c = static_cast<size_t>(result.component[i]);
        for (size_t d = 0; d < directions.size(); ++d) {
            Index& best = extreme[c * directions.size() + d];
            if (best < 0 || points.row(i).dot(directions[d]) > points.row(best).dot(directions[d]))
                best = i;
        }
    }
    std::vector<double> votes(nc, 0.0);
    for (size_t c = 0; c < nc; ++c)
        for (size_t d = 0; d < directions.size(); ++d)
            votes[c] += result.normals.row(extreme[c * directions.size() + d]).dot(directions[d]);
    return signs_of(votes);
}

// Each point's normal dotted with the normal of its nearest reference point (#P).
VecX reference_dots(const MatX3& points, const MatX3& normals, const MatX3& reference_points,
                    const MatX3& reference_normals) {
    if (reference_points.rows() == 0 || reference_normals.rows() != reference_points.rows())
        fail(
            "orienting normals needs reference points with one normal each ({} points, {} "
            "normals)",
            reference_points.rows(), reference_normals.rows());
    const PointTree tree(reference_points);
    VecX dots(points.rows());
    for (Index i = 0; i < points.rows(); ++i)
        dots[i] = normals.row(i).dot(reference_normals.row(tree.nearest(points.row(i).transpose())));
    return dots;
}

}  // namespace

PointNormals estimate_normals(const MatX3& points, const PointNormalOptions& options) {
    PointNormals result = consistent_normals(points, options);
    apply_signs(result, outward_signs(points, result));
    return result;
}

PointNormals estimate_normals(const MatX3& points, const MatX3& reference_points,
                              const MatX3& reference_normals, const PointNormalOptions& options) {
    PointNormals result = consistent_normals(points, options);
    // Each point's normal against its nearest reference normal: the majority per component signs
    // it, and what still disagrees after that tells where the propagation crossed a thin part.
    VecX dots = reference_dots(points, result.normals, reference_points, reference_normals);
    const std::vector<int> signs =
        majority_signs(result.component, result.components, [&](Index i) { return dots[i]; });
    apply_signs(result, signs);
    const Index n = points.rows();
    for (Index i = 0; i < n; ++i) dots[i] *= signs[static_cast<size_t>(result.component[i])];
    // Where the propagation crossed a part thinner than the spacing, a whole region of the
    // component faces inwards: more than kCrossedShare of the points whose reference is clear
    // (|n . r| > kClearCosine) disagree with it. Such a component is signed point by point
    // instead: by the reference where it is clear, by the majority of the k neighbours elsewhere.
    constexpr double kClearCosine = 0.5;
    constexpr double kCrossedShare = 0.05;
    constexpr int kNeighbourSweeps = 3;
    std::vector<Index> clear(static_cast<size_t>(result.components), 0), against(clear);
    for (Index i = 0; i < n; ++i)
        if (std::abs(dots[i]) > kClearCosine) {
            ++clear[static_cast<size_t>(result.component[i])];
            against[static_cast<size_t>(result.component[i])] += dots[i] < 0.0;
        }
    std::vector<char> crossed(clear.size(), 0);
    for (size_t c = 0; c < clear.size(); ++c)
        crossed[c] = static_cast<double>(against[c]) > kCrossedShare * static_cast<double>(clear[c]);
    if (std::none_of(crossed.begin(), crossed.end(), [](char c) { return c != 0; })) return result;
    const Index k = std::clamp<Index>(options.neighbours, 2, n - 1);
    const std::vector<std::vector<Index>> lists = neighbour_lists(points, k);
    for (Index i = 0; i < n; ++i)
        if (crossed[static_cast<size_t>(result.component[i])] && dots[i] < 0.0) result.normals.row(i) *= -1.0;
    for (int sweep = 0; sweep < kNeighbourSweeps; ++sweep)
        for (Index i = 0; i < n; ++i) {
            if (!crossed[static_cast<size_t>(result.component[i])] || std::abs(dots[i]) > kClearCosine) continue;
            Vec3 mean = Vec3::Zero();
            for (const Index j : lists[static_cast<size_t>(i)]) mean += result.normals.row(j).transpose();
            if (result.normals.row(i).dot(mean) < 0.0) result.normals.row(i) *= -1.0;
        }
    result.signed_per_point = static_cast<Index>(std::count(crossed.begin(), crossed.end(), 1));
    return result;
}

std::vector<int> reference_signs(const MatX3& points, const MatX3& normals, const VecXi& component,
                                 Index components, const MatX3& reference_points,
                                 const MatX3& reference_normals) {
    const VecX dots = reference_dots(points, normals, reference_points, reference_normals);
    return majority_signs(component, components, [&](Index i) { return dots[i]; });
}

NormalDisagreement check_given_normals(const MatX3& points, const MatX3& normals,
                                       const PointNormalOptions& options) {
    if (normals.rows() != points.rows())
        fail("{} normals given for {} points", normals.rows(), points.rows());
    PointNormals estimate = consistent_normals(points, options);
    apply_signs(estimate, majority_signs(estimate.component, estimate.components, [&](Index i) {
                    return normals.row(i).dot(estimate.normals.row(i));
                }));
    NormalDisagreement result;
    result.points = points.rows();
    for (Index i = 0; i < points.rows(); ++i)
        if (normals.row(i).dot(estimate.normals.row(i)) < 0.0) result.disagreeing.push_back(i);
    return result;
}

}  // namespace bcid::geometry
