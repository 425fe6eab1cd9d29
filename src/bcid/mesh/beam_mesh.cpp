// Kuhn subdivision of a structured hexahedral grid into tetrahedra.
#include <bcid/mesh/beam_mesh.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>
#include <array>
#include <utility>

namespace bcid::mesh {

TetMesh make_beam(const std::array<int, 3>& nodes, const Vec3& size) {
    for (int a = 0; a < 3; ++a) {
        if (nodes[static_cast<size_t>(a)] < 2)
            fail("beam: need at least 2 nodes along axis {}, got {}", a, nodes[static_cast<size_t>(a)]);
        if (!(size[a] > 0.0)) fail("beam: size along axis {} must be positive, got {}", a, size[a]);
    }
    const int nx = nodes[0], ny = nodes[1], nz = nodes[2];
    TetMesh mesh;
    mesh.rest_positions.resize(Index{nx} * ny * nz, 3);
    const auto id = [&](int i, int j, int k) { return i + nx * (j + ny * k); };
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                mesh.rest_positions.row(id(i, j, k)) =
                    Vec3(size[0] * i / (nx - 1), size[1] * j / (ny - 1), size[2] * k / (nz - 1));

    // Each tet walks from the cell's lower corner to its upper corner along the three axes in
    // one of the 3! orders; the shared face diagonals always join lower to upper corners, so
    // neighbouring cells conform.
    std::array<int, 3> order{0, 1, 2};
    std::vector<std::array<std::array<int, 3>, 4>> pattern;
    do {
        std::array<std::array<int, 3>, 4> tet{};
        std::array<int, 3> corner{0, 0, 0};
        tet[0] = corner;
        for (int s = 0; s < 3; ++s) {
            corner[static_cast<size_t>(order[static_cast<size_t>(s)])] = 1;
            tet[static_cast<size_t>(s) + 1] = corner;
        }
        pattern.push_back(tet);
    } while (std::next_permutation(order.begin(), order.end()));

    const Index cells = Index{nx - 1} * (ny - 1) * (nz - 1);
    mesh.tets.resize(cells * 6, 4);
    Index t = 0;
    for (int k = 0; k < nz - 1; ++k)
        for (int j = 0; j < ny - 1; ++j)
            for (int i = 0; i < nx - 1; ++i)
                for (const auto& tet : pattern) {
                    for (int a = 0; a < 4; ++a) {
                        const auto& c = tet[static_cast<size_t>(a)];
                        mesh.tets(t, a) = id(i + c[0], j + c[1], k + c[2]);
                    }
                    if (signed_volume(mesh.rest_positions, mesh.tets, t) < 0.0)
                        std::swap(mesh.tets(t, 2), mesh.tets(t, 3));
                    ++t;
                }
    return mesh;
}

TetMesh make_paper_beam() { return make_beam({6, 6, 30}, Vec3(0.01, 0.01, 0.06)); }

}  // namespace bcid::mesh
