// Rasterising tet meshes: each tet's voxel-index bounding box, barycentric inside tests.
#include <bcid/imaging/voxelize.hpp>

#include <bcid/core/error.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace bcid::imaging {

namespace {

// Centres on a face are inside within this barycentric tolerance (rounding of the corners).
constexpr double kInsideTolerance = 1e-12;

}  // namespace

void for_each_voxel_in_mesh(const MatX3& positions, const MatX4i& tets, const Image3& grid,
                            const std::function<void(Index, Index, const Vec4&)>& visit) {
    const GridTransform transform(grid);
    std::vector<unsigned char> seen(static_cast<std::size_t>(grid.num_voxels()), 0);
    for (Index t = 0; t < tets.rows(); ++t) {
        Eigen::Matrix<double, 3, 4> c;  // corners in continuous voxel indices
        for (int a = 0; a < 4; ++a) c.col(a) = transform.index(positions.row(tets(t, a)).transpose());
        Mat3 edges;
        edges << c.col(1) - c.col(0), c.col(2) - c.col(0), c.col(3) - c.col(0);
        const double det = edges.determinant();
        if (!std::isfinite(det) || std::abs(det) < 1e-300) continue;  // flat: holds no centre
        const Mat3 inverse = edges.inverse();
        std::array<Index, 3> lo{}, hi{};
        bool empty = false;
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::max<Index>(0, static_cast<Index>(std::ceil(c.row(a).minCoeff() - 1e-9)));
            hi[a] = std::min<Index>(grid.size[a] - 1,
                                    static_cast<Index>(std::floor(c.row(a).maxCoeff() + 1e-9)));
            empty = empty || lo[a] > hi[a];
        }
        if (empty) continue;
        for (Index k = lo[2]; k <= hi[2]; ++k)
            for (Index j = lo[1]; j <= hi[1]; ++j)
                for (Index i = lo[0]; i <= hi[0]; ++i) {
                    const Vec3 b = inverse * (Vec3(static_cast<double>(i), static_cast<double>(j),
                                                   static_cast<double>(k)) -
                                              c.col(0));
                    const double b0 = 1.0 - b.sum();
                    if (b.minCoeff() < -kInsideTolerance || b0 < -kInsideTolerance) continue;
                    const Index v = grid.linear_index(i, j, k);
                    if (seen[static_cast<std::size_t>(v)]) continue;
                    seen[static_cast<std::size_t>(v)] = 1;
                    visit(v, t, Vec4(b0, b.x(), b.y(), b.z()));
                }
    }
}

Image3 voxelize(const MatX3& positions, const MatX4i& tets, const Image3& like, float value,
                const std::string& what) {
    check_image(like, what);
    Image3 out = image_like(like, 0.0f);
    Index inside = 0;
    for_each_voxel_in_mesh(positions, tets, like, [&](Index v, Index, const Vec4&) {
        out.values[static_cast<std::size_t>(v)] = value;
        ++inside;
    });
    if (inside == 0)
        fail("{}: the mesh covers no voxel centre of the image's grid (no overlap, or the mesh is "
             "thinner than a voxel)",
             what);
    return out;
}

}  // namespace bcid::imaging
