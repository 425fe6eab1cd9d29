// Surface repair: vertex merging (merge_vertices), degenerate and duplicate removal, orientation
// by breadth-first propagation across manifold edges, outward sign per closed component.
#include <bcid/mesh/repair_surface.hpp>

#include <bcid/core/error.hpp>
#include <bcid/mesh/merge_vertices.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <queue>
#include <set>
#include <tuple>
#include <vector>

namespace bcid::mesh {

namespace {

double bounding_box_diagonal(const MatX3& positions, const MatX3i& faces) {
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
    Vec3 hi = -lo;
    for (Index f = 0; f < faces.rows(); ++f)
        for (int a = 0; a < 3; ++a) {
            const Vec3 p = positions.row(faces(f, a));
            lo = lo.cwiseMin(p);
            hi = hi.cwiseMax(p);
        }
    return faces.rows() > 0 ? (hi - lo).norm() : 0.0;
}

bool zero_area(const MatX3& positions, const std::array<int, 3>& t, double ratio) {
    const Vec3 p0 = positions.row(t[0]), p1 = positions.row(t[1]), p2 = positions.row(t[2]);
    const double longest_sq =
        std::max({(p1 - p0).squaredNorm(), (p2 - p1).squaredNorm(), (p0 - p2).squaredNorm()});
    return 0.5 * (p1 - p0).cross(p2 - p0).norm() <= ratio * longest_sq;
}

// One triangle's use of an undirected edge (a < b); `forward` if the triangle runs a -> b.
struct EdgeUse {
    int a = 0, b = 0, face = 0;
    bool forward = false;
};

std::vector<EdgeUse> sorted_edge_uses(const MatX3i& faces) {
    std::vector<EdgeUse> uses;
    uses.reserve(static_cast<size_t>(3 * faces.rows()));
    for (Index f = 0; f < faces.rows(); ++f)
        for (int k = 0; k < 3; ++k) {
            const int i = faces(f, k), j = faces(f, (k + 1) % 3);
            uses.push_back({std::min(i, j), std::max(i, j), static_cast<int>(f), i < j});
        }
    std::sort(uses.begin(), uses.end(), [](const EdgeUse& x, const EdgeUse& y) {
        return std::tie(x.a, x.b, x.face) < std::tie(y.a, y.b, y.face);
    });
    return uses;
}

// Calls visit(first, last) for each run of uses of one edge.
template <typename Visit>
void for_each_edge(const std::vector<EdgeUse>& uses, const Visit& visit) {
    for (size_t begin = 0, end = 0; begin < uses.size(); begin = end) {
        end = begin + 1;
        while (end < uses.size() && uses[end].a == uses[begin].a && uses[end].b == uses[begin].b)
            ++end;
        visit(begin, end);
    }
}

struct Neighbour {
    int face = 0;
    bool same_direction = false;  // both triangles run the edge the same way: one must flip
};

// The input triangles that are kept, over merged vertex indices, in input order.
struct KeptTriangles {
    std::vector<std::array<int, 3>> triangles;
    std::vector<int> source;  // input index of each
    Index degenerate = 0;
    Index duplicate = 0;
};

KeptTriangles keep_triangles(const MatX3& positions, const MatX3i& faces,
                             const std::vector<int>& representative, double area_ratio) {
    KeptTriangles kept;
    std::set<std::array<int, 3>> seen;  // sorted vertex triples: any order or orientation
    for (Index f = 0; f < faces.rows(); ++f) {
        std::array<int, 3> t{};
        for (int a = 0; a < 3; ++a)
            t[static_cast<size_t>(a)] = representative[static_cast<size_t>(faces(f, a))];
        if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0] || zero_area(positions, t, area_ratio)) {
            ++kept.degenerate;
            continue;
        }
        std::array<int, 3> key = t;
        std::sort(key.begin(), key.end());
        if (!seen.insert(key).second) {
            ++kept.duplicate;
            continue;
        }
        kept.triangles.push_back(t);
        kept.source.push_back(static_cast<int>(f));
    }
    return kept;
}

// Relative flips (1: reverse) that make each component consistent across its manifold edges,
// found breadth first from the component's first triangle; fills face_component and the
// components' triangle counts, and returns the edges left inconsistent (non-orientable).
Index propagate_orientation(const std::vector<std::vector<Neighbour>>& adjacency,
                            std::vector<char>& flip, SurfaceRepair& result) {
    const Index nf = static_cast<Index>(adjacency.size());
    flip.assign(static_cast<size_t>(nf), 0);
    result.face_component = VecXi::Constant(nf, -1);
    Index conflicts_twice = 0;  // each conflicting edge is seen from both of its triangles
    std::queue<int> queue;
    for (Index seed = 0; seed < nf; ++seed) {
        if (result.face_component[seed] >= 0) continue;
        const int c = static_cast<int>(result.components.size());
        result.components.emplace_back();
        result.face_component[seed] = c;
        queue.push(static_cast<int>(seed));
        while (!queue.empty()) {
            const int f = queue.front();
            queue.pop();
            ++result.components.back().faces;
            for (const Neighbour& n : adjacency[static_cast<size_t>(f)]) {
                const char wanted =
                    static_cast<char>(flip[static_cast<size_t>(f)] ^ n.same_direction);
                if (result.face_component[n.face] < 0) {
                    result.face_component[n.face] = c;
                    flip[static_cast<size_t>(n.face)] = wanted;
                    queue.push(n.face);
                } else if (flip[static_cast<size_t>(n.face)] != wanted) {
                    ++conflicts_twice;
                }
            }
        }
    }
    return conflicts_twice / 2;
}

// Per component, whether each of its edges is used by exactly two of its triangles running
// it in opposite directions once flipped.
std::vector<char> closed_components(const std::vector<EdgeUse>& uses, const VecXi& component,
                                    const std::vector<char>& flip, size_t num_components) {
    std::vector<char> closed(num_components, 1);
    for_each_edge(uses, [&](size_t begin, size_t end) {
        for (size_t u = begin; u < end; ++u) {
            const int c = component[uses[u].face];
            int count = 0, forward = 0;
            for (size_t v = begin; v < end; ++v) {
                if (component[uses[v].face] != c) continue;
                ++count;
                forward += uses[v].forward != (flip[static_cast<size_t>(uses[v].face)] != 0);
            }
            if (count != 2 || forward != 1) closed[static_cast<size_t>(c)] = 0;
        }
    });
    return closed;
}

// Copies the used representatives into `result.surface` in input order and fills vertex_map,
// the merged and unused counts, and the faces over the new indices.
void compact_vertices(const MatX3& positions, const std::vector<int>& representative,
                      const KeptTriangles& kept, SurfaceRepair& result) {
    const Index nv = positions.rows();
    std::vector<int> compact(static_cast<size_t>(nv), -1);
    for (const auto& t : kept.triangles)
        for (const int v : t) compact[static_cast<size_t>(v)] = 0;
    int count = 0;
    for (int& c : compact)
        if (c == 0) c = count++;
    result.surface.positions.resize(count, 3);
    result.vertex_map.resize(nv);
    for (Index i = 0; i < nv; ++i) {
        const int r = representative[static_cast<size_t>(i)];
        result.vertex_map[i] = compact[static_cast<size_t>(r)];
        if (r != i)
            ++result.report.merged_vertices;
        else if (compact[static_cast<size_t>(i)] < 0)
            ++result.report.unused_vertices;
        else
            result.surface.positions.row(compact[static_cast<size_t>(i)]) = positions.row(i);
    }
    const Index nf = static_cast<Index>(kept.triangles.size());
    result.surface.faces.resize(nf, 3);
    result.source_face.resize(nf);
    for (Index f = 0; f < nf; ++f) {
        for (int a = 0; a < 3; ++a)
            result.surface.faces(f, a) = compact[static_cast<size_t>(
                kept.triangles[static_cast<size_t>(f)][static_cast<size_t>(a)])];
        result.source_face[f] = kept.source[static_cast<size_t>(f)];
    }
}

}  // namespace

SurfaceRepair repair_surface(const SurfaceMesh& input, const RepairOptions& options) {
    BCID_ASSERT(input.faces.rows() == 0 ||
                    (input.faces.minCoeff() >= 0 && input.faces.maxCoeff() < input.num_vertices()),
                "repair_surface: face index out of range");
    SurfaceRepair result;
    SurfaceRepairReport& report = result.report;
    report.input_vertices = input.num_vertices();
    report.input_triangles = input.num_faces();

    const double tolerance =
        options.merge_tolerance * bounding_box_diagonal(input.positions, input.faces);
    const std::vector<int> representative = coincident_representatives(input.positions, tolerance);
    const KeptTriangles kept =
        keep_triangles(input.positions, input.faces, representative, options.degenerate_area_ratio);
    report.degenerate_triangles = kept.degenerate;
    report.duplicate_triangles = kept.duplicate;
    compact_vertices(input.positions, representative, kept, result);
    SurfaceMesh& surface = result.surface;
    const Index nf = surface.num_faces();

    // Edges: boundary (one triangle), manifold (two: adjacency), non-manifold (more).
    const std::vector<EdgeUse> uses = sorted_edge_uses(surface.faces);
    std::vector<std::vector<Neighbour>> adjacency(static_cast<size_t>(nf));
    for_each_edge(uses, [&](size_t begin, size_t end) {
        if (end - begin == 1) ++report.boundary_edges;
        if (end - begin > 2) ++report.non_manifold_edges;
        if (end - begin != 2) return;
        const EdgeUse& x = uses[begin];
        const EdgeUse& y = uses[begin + 1];
        adjacency[static_cast<size_t>(x.face)].push_back({y.face, x.forward == y.forward});
        adjacency[static_cast<size_t>(y.face)].push_back({x.face, x.forward == y.forward});
    });
    std::vector<char> flip;
    report.orientation_conflicts = propagate_orientation(adjacency, flip, result);
    const size_t nc = result.components.size();
    report.components = static_cast<Index>(nc);
    const std::vector<char> closed = closed_components(uses, result.face_component, flip, nc);

    // Sign per component: outward volume if closed, else the majority of input orientations.
    const Vec3 origin = surface.positions.colwise().mean().transpose();  // conditions the sum
    std::vector<double> volume(nc, 0.0);
    std::vector<Index> reversed(nc, 0);
    for (Index f = 0; f < nf; ++f) {
        const size_t c = static_cast<size_t>(result.face_component[f]);
        const Vec3 p0 = surface.positions.row(surface.faces(f, 0)).transpose() - origin;
        const Vec3 p1 = surface.positions.row(surface.faces(f, 1)).transpose() - origin;
        const Vec3 p2 = surface.positions.row(surface.faces(f, 2)).transpose() - origin;
        const double v = p0.dot(p1.cross(p2)) / 6.0;
        volume[c] += flip[static_cast<size_t>(f)] ? -v : v;
        reversed[c] += flip[static_cast<size_t>(f)];
    }
    std::vector<char> invert(nc, 0);
    for (size_t c = 0; c < nc; ++c) {
        SurfaceComponent& component = result.components[c];
        component.closed = closed[c] != 0;
        component.volume = component.closed ? std::abs(volume[c]) : 0.0;
        invert[c] = component.closed ? volume[c] < 0.0 : 2 * reversed[c] > component.faces;
        report.closed_components += component.closed ? 1 : 0;
    }
    for (Index f = 0; f < nf; ++f)
        if (flip[static_cast<size_t>(f)] != invert[static_cast<size_t>(result.face_component[f])]) {
            std::swap(surface.faces(f, 1), surface.faces(f, 2));
            ++report.flipped_triangles;
        }
    report.closed = nf > 0 && report.closed_components == report.components;
    return result;
}

std::string describe(const SurfaceRepairReport& report) {
    std::string line;
    const auto add = [&line](Index count, const std::string& text) {
        if (count == 0) return;
        line += fmt::format("{}{}", line.empty() ? "" : "; ", text);
    };
    add(report.merged_vertices,
        fmt::format("merged {} coincident vertices", report.merged_vertices));
    add(report.degenerate_triangles,
        fmt::format("removed {} degenerate triangles", report.degenerate_triangles));
    add(report.duplicate_triangles,
        fmt::format("removed {} duplicated triangles", report.duplicate_triangles));
    add(report.flipped_triangles, fmt::format("flipped {} triangles", report.flipped_triangles));
    add(report.unused_vertices, fmt::format("dropped {} unused vertices", report.unused_vertices));
    add(report.non_manifold_edges,
        fmt::format("kept {} non-manifold edges", report.non_manifold_edges));
    add(report.orientation_conflicts,
        fmt::format("{} edges cannot be oriented consistently (non-orientable surface)",
                    report.orientation_conflicts));
    add(report.closed ? 0 : 1,
        fmt::format("open: {} boundary edges, {} of {} components closed", report.boundary_edges,
                    report.closed_components, report.components));
    return line;
}

}  // namespace bcid::mesh
