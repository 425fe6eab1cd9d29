// Shared builders of the imaging tests: oblique grids, labelled balls, a ball's tet mesh.
#pragma once

#include <bcid/imaging/image3.hpp>
#include <bcid/mesh/tet_mesh.hpp>

#include "support/surface_meshes.hpp"
#include "unit/mesh/io/io_test_support.hpp"

#include <Eigen/Geometry>

#include <filesystem>
#include <string>

namespace bcid::imaging::test {

namespace fs = std::filesystem;

/// A direction matrix: the rotation by `degrees` about `axis`.
inline Mat3 rotation(double degrees, const Vec3& axis) {
    return Eigen::AngleAxisd(degrees * 3.14159265358979323846 / 180.0, axis.normalized())
        .toRotationMatrix();
}

/// An image of n^3 voxels filled by value(world position of the voxel centre).
template <typename F>
Image3 image_of(std::array<Index, 3> size, const Vec3& origin, const Vec3& spacing,
                const Mat3& direction, F&& value) {
    Image3 image;
    image.size = size;
    image.origin = origin;
    image.spacing = spacing;
    image.direction = direction;
    image.values.resize(static_cast<std::size_t>(image.num_voxels()));
    const GridTransform grid(image);
    for (Index k = 0; k < size[2]; ++k)
        for (Index j = 0; j < size[1]; ++j)
            for (Index i = 0; i < size[0]; ++i)
                image.values[static_cast<std::size_t>(image.linear_index(i, j, k))] =
                    value(grid.world(Vec3(static_cast<double>(i), static_cast<double>(j),
                                          static_cast<double>(k))));
    return image;
}

/// The grid's centre in world coordinates.
inline Vec3 grid_centre(const Image3& image) {
    const GridTransform grid(image);
    return grid.world(0.5 * Vec3(static_cast<double>(image.size[0] - 1),
                                 static_cast<double>(image.size[1] - 1),
                                 static_cast<double>(image.size[2] - 1)));
}

/// A tet mesh of the ball of `radius` about `centre`: an icosphere's triangles joined to the
/// centre (20 4^levels tets, positively oriented).
inline mesh::TetMesh ball_mesh(int levels, double radius, const Vec3& centre) {
    const mesh::SurfaceMesh s = bcid::test::icosphere(levels, radius);
    mesh::TetMesh m;
    m.rest_positions.resize(s.num_vertices() + 1, 3);
    m.rest_positions.topRows(s.num_vertices()) = s.positions.rowwise() + centre.transpose();
    m.rest_positions.row(s.num_vertices()) = centre.transpose();
    m.tets.resize(s.num_faces(), 4);
    const int c = static_cast<int>(s.num_vertices());
    for (Index f = 0; f < s.num_faces(); ++f) {
        m.tets.row(f) << c, s.faces(f, 0), s.faces(f, 1), s.faces(f, 2);
        if (mesh::signed_volume(m.rest_positions, m.tets, f) < 0) std::swap(m.tets(f, 1), m.tets(f, 2));
    }
    return m;
}

/// A fresh temporary directory, removed with its content (the mesh I/O tests' one).
using mesh::io::test::TempDir;

/// The message of the bcid::Error `body` throws ("" if none).
template <typename F>
std::string error_of(F&& body) {
    try {
        body();
    } catch (const bcid::Error& e) {
        return e.what();
    }
    return "";
}

}  // namespace bcid::imaging::test
