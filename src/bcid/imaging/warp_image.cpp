// Warping: inside the registered mesh by barycentric pull-back, outside by an extended
// displacement.
#include <bcid/imaging/warp_image.hpp>

#include <bcid/core/error.hpp>
#include <bcid/geometry/point_tree.hpp>
#include <bcid/imaging/voxelize.hpp>
#include <bcid/mesh/extract_boundary.hpp>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <vector>

namespace bcid::imaging {

namespace {

float sample(const Image3& image, const GridTransform& grid, const Vec3& x,
             const WarpOptions& options) {
    const Vec3 ijk = grid.index(x);
    return options.interpolation == Interpolation::Linear
               ? sample_linear(image, ijk, options.outside)
               : sample_nearest(image, ijk, options.outside);
}

}  // namespace

Image3 warp_image(const MatX3& source_positions, const MatX3& registered_positions,
                  const MatX4i& tets, const Image3& image, const Image3& reference,
                  const WarpOptions& options, const std::string& what, WarpReport* report) {
    check_image(image, what);
    check_image(reference, what + " (reference grid)");
    if (source_positions.rows() != registered_positions.rows())
        fail("{}: the source mesh has {} nodes, the registered one {}", what,
             source_positions.rows(), registered_positions.rows());
    if (tets.rows() == 0) fail("{}: the mesh has no tetrahedra", what);
    if (options.neighbours < 1) fail("{}: at least one neighbour is needed", what);
    const GridTransform from(image);
    const GridTransform onto(reference);
    Image3 out = image_like(reference, options.outside);
    std::vector<unsigned char> inside(static_cast<std::size_t>(reference.num_voxels()), 0);
    Index inside_count = 0;
    for_each_voxel_in_mesh(registered_positions, tets, reference, [&](Index v, Index t, const Vec4& b) {
        Vec3 x = Vec3::Zero();
        for (int a = 0; a < 4; ++a) x += b[a] * source_positions.row(tets(t, a)).transpose();
        out.values[static_cast<std::size_t>(v)] = sample(image, from, x, options);
        inside[static_cast<std::size_t>(v)] = 1;
        ++inside_count;
    });

    // The displacement of the registered boundary nodes, extended outside.
    const mesh::BoundarySurface boundary = mesh::extract_boundary(tets, registered_positions.rows());
    MatX3 nodes(boundary.nodes.size(), 3);
    MatX3 motion(boundary.nodes.size(), 3);
    for (Index k = 0; k < boundary.nodes.size(); ++k) {
        nodes.row(k) = registered_positions.row(boundary.nodes[k]);
        motion.row(k) = registered_positions.row(boundary.nodes[k]) - source_positions.row(boundary.nodes[k]);
    }
    const geometry::PointTree tree(nodes);
    const Index nx = reference.size[0], ny = reference.size[1];
    tbb::parallel_for(tbb::blocked_range<Index>(0, reference.num_voxels(), 4096),
                      [&](const tbb::blocked_range<Index>& range) {
        for (Index v = range.begin(); v != range.end(); ++v) {
            if (inside[static_cast<std::size_t>(v)]) continue;
            const Vec3 ijk(static_cast<double>(v % nx), static_cast<double>((v / nx) % ny),
                           static_cast<double>(v / (nx * ny)));
            const Vec3 x = onto.world(ijk);
            Vec3 u = Vec3::Zero();
            double weights = 0.0;
            for (const Index k : tree.nearest(x, options.neighbours)) {
                const double d2 = (nodes.row(k).transpose() - x).squaredNorm();
                if (d2 == 0.0) {  // on a node: its own displacement
                    u = motion.row(k).transpose();
                    weights = 1.0;
                    break;
                }
                u += motion.row(k).transpose() / d2;
                weights += 1.0 / d2;
            }
            out.values[static_cast<std::size_t>(v)] = sample(image, from, x - u / weights, options);
        }
    });
    if (report) {
        report->inside_voxels = inside_count;
        report->outside_voxels = reference.num_voxels() - inside_count;
    }
    return out;
}

}  // namespace bcid::imaging
