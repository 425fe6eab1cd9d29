// Tiny meshes built in code for unit tests.
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/mesh/beam_mesh.hpp>
#include <bcid/mesh/tet_mesh.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <random>

namespace bcid::test {

/// One positively oriented tet with corners at the origin and the unit axes (scaled).
inline mesh::TetMesh single_tet(double scale = 1.0) {
    mesh::TetMesh m;
    m.rest_positions.resize(4, 3);
    m.rest_positions << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
    m.rest_positions *= scale;
    m.tets.resize(1, 4);
    m.tets << 0, 1, 2, 3;
    return m;
}

/// The unit cube split into five tets (one central), side `side`.
inline mesh::TetMesh cube_five_tets(double side = 1.0) {
    mesh::TetMesh m;
    m.rest_positions.resize(8, 3);
    m.rest_positions << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1;
    m.rest_positions *= side;
    m.tets.resize(5, 4);
    m.tets << 0, 1, 3, 4, 1, 2, 3, 6, 1, 4, 5, 6, 3, 4, 6, 7, 1, 3, 4, 6;
    for (Index t = 0; t < 5; ++t)
        if (mesh::signed_volume(m.rest_positions, m.tets, t) < 0) std::swap(m.tets(t, 2), m.tets(t, 3));
    return m;
}

/// A coarse egg: make_beam's grid of n x n x n nodes on the cube [-1, 1]^3 mapped onto the ball
/// (x' = x sqrt(1 - y^2 / 2 - z^2 / 2 + y^2 z^2 / 3) and cyclically: the cube's faces become
/// curved patches of the sphere) and scaled to the ellipsoid of semi-axes `semi` (m) about the
/// origin; interior nodes and tets as the grid's.
inline mesh::TetMesh coarse_egg(int n, const Vec3& semi) {
    mesh::TetMesh m = mesh::make_beam({n, n, n}, Vec3(2, 2, 2));
    for (Index i = 0; i < m.rest_positions.rows(); ++i) {
        const Vec3 p = m.rest_positions.row(i).transpose() - Vec3::Ones();
        const Vec3 q = p.cwiseProduct(p);
        const Vec3 ball(p.x() * std::sqrt(1 - q.y() / 2 - q.z() / 2 + q.y() * q.z() / 3),
                        p.y() * std::sqrt(1 - q.z() / 2 - q.x() / 2 + q.z() * q.x() / 3),
                        p.z() * std::sqrt(1 - q.x() / 2 - q.y() / 2 + q.x() * q.y() / 3));
        m.rest_positions.row(i) = ball.cwiseProduct(semi).transpose();
    }
    return m;
}

/// A random rotation matrix (seeded generator).
inline Mat3 random_rotation(std::mt19937& rng) {
    std::normal_distribution<double> n(0.0, 1.0);
    Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
    q.normalize();
    return q.toRotationMatrix();
}

}  // namespace bcid::test
