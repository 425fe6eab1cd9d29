// Boundary extraction by counting tet faces (each interior face is shared by two tets).
#include <bcid/mesh/extract_boundary.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>
#include <array>
#include <vector>

namespace bcid::mesh {

namespace {
// Outward faces of a positively oriented tet (0, 1, 2, 3).
constexpr int kTetFaces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

struct FaceRecord {
    std::array<int, 3> key;  // sorted node indices
    std::array<int, 3> oriented;
    int tet;
};
}  // namespace

SurfaceMesh BoundarySurface::compact(const MatX3& positions) const {
    SurfaceMesh s;
    s.positions.resize(nodes.size(), 3);
    std::vector<int> local(static_cast<size_t>(positions.rows()), -1);
    for (Index k = 0; k < nodes.size(); ++k) {
        s.positions.row(k) = positions.row(nodes[k]);
        local[static_cast<size_t>(nodes[k])] = static_cast<int>(k);
    }
    s.faces.resize(faces.rows(), 3);
    for (Index f = 0; f < faces.rows(); ++f)
        for (int a = 0; a < 3; ++a) s.faces(f, a) = local[static_cast<size_t>(faces(f, a))];
    return s;
}

BoundarySurface extract_boundary(const MatX4i& tets, Index num_nodes) {
    std::vector<FaceRecord> records;
    records.reserve(static_cast<size_t>(tets.rows()) * 4);
    for (Index t = 0; t < tets.rows(); ++t)
        for (const auto& face : kTetFaces) {
            FaceRecord r{};
            for (int a = 0; a < 3; ++a) r.oriented[a] = tets(t, face[a]);
            r.key = r.oriented;
            std::sort(r.key.begin(), r.key.end());
            r.tet = static_cast<int>(t);
            records.push_back(r);
        }
    // Sorted by key: bucketed by the key's first node (a counting sort), then each bucket, a
    // node's few faces, by the rest of the key.
    {
        std::vector<size_t> start(static_cast<size_t>(num_nodes) + 1, 0);
        for (const FaceRecord& r : records) {
            if (r.key[0] < 0 || r.key[2] >= num_nodes)
                fail("tet {} has a node index outside 0..{}", r.tet, num_nodes - 1);
            ++start[static_cast<size_t>(r.key[0]) + 1];
        }
        for (size_t v = 0; v < static_cast<size_t>(num_nodes); ++v) start[v + 1] += start[v];
        std::vector<FaceRecord> sorted(records.size());
        std::vector<size_t> next(start.begin(), start.end() - 1);
        for (const FaceRecord& r : records) sorted[next[static_cast<size_t>(r.key[0])]++] = r;
        for (size_t v = 0; v < static_cast<size_t>(num_nodes); ++v)
            std::sort(sorted.begin() + static_cast<std::ptrdiff_t>(start[v]),
                      sorted.begin() + static_cast<std::ptrdiff_t>(start[v + 1]),
                      [](const FaceRecord& a, const FaceRecord& b) { return a.key < b.key; });
        records = std::move(sorted);
    }
    std::vector<const FaceRecord*> boundary;
    for (size_t i = 0; i < records.size();) {
        size_t j = i;
        while (j < records.size() && records[j].key == records[i].key) ++j;
        if (j - i == 1) boundary.push_back(&records[i]);
        if (j - i > 2)
            fail("face ({}, {}, {}) is shared by {} tetrahedra (non-manifold volume mesh)",
                 records[i].key[0], records[i].key[1], records[i].key[2], j - i);
        i = j;
    }
    // Keep the faces in the order of their tets, for a deterministic, readable numbering.
    std::sort(boundary.begin(), boundary.end(), [](const FaceRecord* a, const FaceRecord* b) {
        return a->tet != b->tet ? a->tet < b->tet : a->oriented < b->oriented;
    });
    BoundarySurface out;
    out.faces.resize(static_cast<Index>(boundary.size()), 3);
    out.face_tets.resize(static_cast<Index>(boundary.size()));
    std::vector<char> on_boundary(static_cast<size_t>(num_nodes), 0);
    for (size_t f = 0; f < boundary.size(); ++f) {
        for (int a = 0; a < 3; ++a) {
            out.faces(static_cast<Index>(f), a) = boundary[f]->oriented[a];
            on_boundary[static_cast<size_t>(boundary[f]->oriented[a])] = 1;
        }
        out.face_tets[static_cast<Index>(f)] = boundary[f]->tet;
    }
    out.nodes.resize(std::count(on_boundary.begin(), on_boundary.end(), 1));
    Index k = 0;
    for (Index v = 0; v < num_nodes; ++v)
        if (on_boundary[static_cast<size_t>(v)]) out.nodes[k++] = static_cast<int>(v);
    return out;
}

BoundarySurface extract_closed_boundary(const MatX3& positions, const MatX4i& tets,
                                        const std::string& source) {
    BoundarySurface b;
    try {
        b = extract_boundary(tets, positions.rows());
    } catch (const Error& e) {
        fail("{}: {}", source, e.what());
    }
    check_closed(b.compact(positions), source + " (boundary surface)");
    for (const Index k : pinched_vertices(b.compact(positions))) b.pinched.push_back(b.nodes[k]);
    return b;
}

std::string describe_pinched(const BoundarySurface& b) {
    if (b.pinched.empty()) return "";
    std::string nodes;
    for (size_t i = 0; i < std::min<size_t>(b.pinched.size(), 5); ++i)
        nodes += fmt::format("{}{}", i ? ", " : "", b.pinched[i]);
    return fmt::format("{} boundary node{} where parts of the surface touch at a point (node{} {}{}): "
                       "accepted; the surface normal there averages the parts",
                       b.pinched.size(), b.pinched.size() == 1 ? "" : "s", b.pinched.size() == 1 ? "" : "s", nodes,
                       b.pinched.size() > 5 ? ", ..." : "");
}

}  // namespace bcid::mesh
