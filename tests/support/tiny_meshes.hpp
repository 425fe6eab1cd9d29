// Tiny meshes built in code for unit tests.
#pragma once

#include <bcid/core/types.hpp>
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

/// A random rotation matrix (seeded generator).
inline Mat3 random_rotation(std::mt19937& rng) {
    std::normal_distribution<double> n(0.0, 1.0);
    Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
    q.normalize();
    return q.toRotationMatrix();
}

}  // namespace bcid::test
