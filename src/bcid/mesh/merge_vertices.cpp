// Coincident vertices on a hash grid of cells the size of the tolerance: a match lies in one of
// the 27 cells around a vertex.
#include <bcid/mesh/merge_vertices.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace bcid::mesh {

namespace {

using Cell = std::array<std::int64_t, 3>;

struct CellHash {
    size_t operator()(const Cell& c) const {
        size_t h = 0;
        for (const std::int64_t v : c) h = h * 1000003u ^ std::hash<std::int64_t>{}(v);
        return h;
    }
};

// Grid cell of a coordinate in cells: clamped so that the cast and the neighbours' +-1 stay in
// range for huge spans (a far cell holds the far points together; distances still decide); a
// non-finite coordinate, which matches nothing, goes to cell 0.
std::int64_t cell_index(double cells) {
    constexpr double kLimit = 4.0e18;  // < 2^62
    if (std::isnan(cells)) return 0;
    return static_cast<std::int64_t>(std::floor(std::clamp(cells, -kLimit, kLimit)));
}

}  // namespace

std::vector<int> coincident_representatives(const MatX3& positions, double tolerance) {
    const Index nv = positions.rows();
    std::vector<int> representative(static_cast<size_t>(nv));
    if (nv == 0) return representative;
    // Cells counted from the lowest corner, so that their indices stay within the box / tolerance.
    const Vec3 lo = positions.colwise().minCoeff().transpose();
    const double cell_size = tolerance > 0.0 ? tolerance : 1.0;
    const int reach = tolerance > 0.0 ? 1 : 0;
    std::unordered_map<Cell, std::vector<int>, CellHash> grid;
    for (Index i = 0; i < nv; ++i) {
        const Vec3 p = positions.row(i).transpose();
        Cell cell{};
        for (int k = 0; k < 3; ++k)
            cell[static_cast<size_t>(k)] = cell_index((p[k] - lo[k]) / cell_size);
        int found = -1;
        for (int dx = -reach; dx <= reach; ++dx)
            for (int dy = -reach; dy <= reach; ++dy)
                for (int dz = -reach; dz <= reach; ++dz) {
                    const auto it = grid.find({cell[0] + dx, cell[1] + dy, cell[2] + dz});
                    if (it == grid.end()) continue;
                    for (const int j : it->second)
                        if ((found < 0 || j < found) &&
                            (positions.row(j).transpose() - p).norm() <= tolerance)
                            found = j;
                }
        representative[static_cast<size_t>(i)] = found >= 0 ? found : static_cast<int>(i);
        if (found < 0) grid[cell].push_back(static_cast<int>(i));
    }
    return representative;
}

SurfaceMesh merge_coincident_vertices(const SurfaceMesh& surface, double tolerance) {
    const std::vector<int> representative =
        coincident_representatives(surface.positions, tolerance);
    std::vector<int> index(representative.size(), -1);
    int count = 0;
    for (size_t i = 0; i < representative.size(); ++i)
        if (representative[i] == static_cast<int>(i)) index[i] = count++;
    SurfaceMesh merged;
    merged.positions.resize(count, 3);
    for (size_t i = 0; i < representative.size(); ++i)
        if (index[i] >= 0)
            merged.positions.row(index[i]) = surface.positions.row(static_cast<Index>(i));
    merged.faces.resize(surface.num_faces(), 3);
    for (Index f = 0; f < surface.num_faces(); ++f)
        for (int a = 0; a < 3; ++a)
            merged.faces(f, a) = index[static_cast<size_t>(
                representative[static_cast<size_t>(surface.faces(f, a))])];
    return merged;
}

}  // namespace bcid::mesh
