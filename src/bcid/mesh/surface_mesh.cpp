// Area, enclosed volume and validity checks of triangle surfaces.
#include <bcid/mesh/surface_mesh.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

namespace bcid::mesh {

namespace {
Vec3 vertex(const SurfaceMesh& s, Index f, int k) { return s.positions.row(s.faces(f, k)); }
}  // namespace

double surface_area(const SurfaceMesh& surface) {
    double area = 0.0;
    for (Index f = 0; f < surface.num_faces(); ++f)
        area += 0.5 * (vertex(surface, f, 1) - vertex(surface, f, 0))
                          .cross(vertex(surface, f, 2) - vertex(surface, f, 0))
                          .norm();
    return area;
}

double enclosed_volume(const SurfaceMesh& surface) {
    double volume = 0.0;
    for (Index f = 0; f < surface.num_faces(); ++f)
        volume += vertex(surface, f, 0).dot(vertex(surface, f, 1).cross(vertex(surface, f, 2)));
    return volume / 6.0;
}

void check_surface(const SurfaceMesh& surface, const std::string& source) {
    const Index nv = surface.num_vertices();
    if (nv == 0 || surface.num_faces() == 0)
        fail("{}: empty surface ({} vertices, {} triangles)", source, nv, surface.num_faces());
    for (Index i = 0; i < nv; ++i)
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(surface.positions(i, k)))
                fail("{}: vertex {} has a non-finite coordinate", source, i);
    for (Index f = 0; f < surface.num_faces(); ++f)
        for (int a = 0; a < 3; ++a) {
            const int v = surface.faces(f, a);
            if (v < 0 || v >= nv)
                fail("{}: triangle {} refers to vertex {}, outside 0..{}", source, f, v, nv - 1);
            if (surface.faces(f, (a + 1) % 3) == v)
                fail("{}: triangle {} repeats vertex {}", source, f, v);
        }
}

void check_closed(const SurfaceMesh& surface, const std::string& source) {
    check_surface(surface, source);
    // Directed half-edges: each undirected edge must appear once in each direction.
    std::map<std::pair<int, int>, int> directed;
    for (Index f = 0; f < surface.num_faces(); ++f)
        for (int a = 0; a < 3; ++a) {
            const int i = surface.faces(f, a);
            const int j = surface.faces(f, (a + 1) % 3);
            if (++directed[{i, j}] > 1)
                fail("{}: edge ({}, {}) is used twice in the same direction (non-manifold or "
                     "inconsistently oriented surface, triangle {})",
                     source, i, j, f);
        }
    for (const auto& [edge, count] : directed) {
        (void)count;
        if (!directed.count({edge.second, edge.first}))
            fail("{}: edge ({}, {}) has only one triangle: the surface is open", source,
                 edge.first, edge.second);
    }
}

std::vector<Index> pinched_vertices(const SurfaceMesh& surface) {
    // The outgoing half-edges around each vertex (wedges from -> to) form one cycle when its
    // triangles make one fan; on a closed, consistently oriented surface each `from` is unique.
    std::vector<std::vector<std::pair<int, int>>> fan(static_cast<size_t>(surface.num_vertices()));
    for (Index f = 0; f < surface.num_faces(); ++f)
        for (int a = 0; a < 3; ++a)
            fan[static_cast<size_t>(surface.faces(f, a))].emplace_back(
                surface.faces(f, (a + 1) % 3), surface.faces(f, (a + 2) % 3));
    std::vector<Index> pinched;
    for (size_t v = 0; v < fan.size(); ++v) {
        const auto& wedges = fan[v];
        if (wedges.empty()) continue;
        std::map<int, int> next;
        for (const auto& [from, to] : wedges) next[from] = to;
        int current = wedges.front().first;
        size_t steps = 0;
        do {
            const auto it = next.find(current);
            if (it == next.end()) break;
            current = it->second;
            ++steps;
        } while (current != wedges.front().first && steps <= wedges.size());
        if (steps != wedges.size()) pinched.push_back(static_cast<Index>(v));
    }
    return pinched;
}

void check_closed_manifold(const SurfaceMesh& surface, const std::string& source) {
    check_closed(surface, source);
    const std::vector<Index> pinched = pinched_vertices(surface);
    if (!pinched.empty())
        fail("{}: vertex {} is non-manifold (its triangles form more than one fan)", source, pinched.front());
}

}  // namespace bcid::mesh
