// Connected components of a node set over surface or mesh edges (union-find with path halving).
#include <bcid/metrics/constraint_regions.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>

namespace bcid::metrics {

namespace {

Index find_root(std::vector<Index>& parent, Index i) {
    while (parent[static_cast<size_t>(i)] != i) {
        const Index grand = parent[static_cast<size_t>(parent[static_cast<size_t>(i)])];
        parent[static_cast<size_t>(i)] = grand;
        i = grand;
    }
    return i;
}

// Regions of `nodes` joined over the edges that `for_each_edge(join)` passes to join(a, b, e)
// (e: the index of the face or tetrahedron the edge comes from, for messages).
template <typename ForEachEdge>
std::vector<ConstraintRegion> regions_over_edges(const char* what, Index num_nodes,
                                                 const std::vector<Index>& nodes, const VecXi& kinds,
                                                 ForEachEdge&& for_each_edge) {
    if (kinds.size() != 0 && kinds.size() != num_nodes)
        fail("{} constraint kinds for {} nodes: one kind per node", kinds.size(), num_nodes);
    std::vector<char> in_set(static_cast<size_t>(num_nodes), 0);
    for (const Index i : nodes) {
        if (i < 0 || i >= num_nodes) fail("node {} is outside 0..{}", i, num_nodes - 1);
        in_set[static_cast<size_t>(i)] = 1;
    }
    const auto kind_of = [&](Index i) { return kinds.size() ? kinds[i] : 0; };
    std::vector<Index> parent(static_cast<size_t>(num_nodes));
    for (Index i = 0; i < num_nodes; ++i) parent[static_cast<size_t>(i)] = i;
    for_each_edge([&](Index a, Index b, Index e) {
        if (a < 0 || a >= num_nodes || b < 0 || b >= num_nodes)
            fail("{} {} has a node outside 0..{}", what, e, num_nodes - 1);
        if (!in_set[static_cast<size_t>(a)] || !in_set[static_cast<size_t>(b)] || kind_of(a) != kind_of(b))
            return;
        const Index ra = find_root(parent, a), rb = find_root(parent, b);
        // The smaller root stays: a region's root is then its smallest node.
        parent[static_cast<size_t>(std::max(ra, rb))] = std::min(ra, rb);
    });
    std::vector<Index> sorted(nodes);
    std::sort(sorted.begin(), sorted.end());
    sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
    // In ascending order a region's root (its smallest node) comes first and opens it.
    std::vector<size_t> region_of_root(static_cast<size_t>(num_nodes));
    std::vector<ConstraintRegion> regions;
    for (const Index i : sorted) {
        const Index root = find_root(parent, i);
        if (root == i) {
            region_of_root[static_cast<size_t>(i)] = regions.size();
            regions.push_back({{}, kind_of(i)});
        }
        regions[region_of_root[static_cast<size_t>(root)]].nodes.push_back(i);
    }
    return regions;
}

}  // namespace

std::vector<ConstraintRegion> constraint_regions(const MatX3i& faces, Index num_nodes,
                                                 const std::vector<Index>& nodes,
                                                 const VecXi& kinds) {
    return regions_over_edges("face", num_nodes, nodes, kinds, [&](const auto& join) {
        for (Index f = 0; f < faces.rows(); ++f)
            for (int k = 0; k < 3; ++k) join(faces(f, k), faces(f, (k + 1) % 3), f);
    });
}

std::vector<ConstraintRegion> constraint_regions(const MatX4i& tets, Index num_nodes,
                                                 const std::vector<Index>& nodes,
                                                 const VecXi& kinds) {
    return regions_over_edges("tetrahedron", num_nodes, nodes, kinds, [&](const auto& join) {
        for (Index t = 0; t < tets.rows(); ++t)
            for (int a = 0; a < 4; ++a)
                for (int b = a + 1; b < 4; ++b) join(tets(t, a), tets(t, b), t);
    });
}

}  // namespace bcid::metrics
