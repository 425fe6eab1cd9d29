// Structured beam meshes: a grid of hexahedra, each split into six tetrahedra (the paper's beam).
#pragma once

#include <bcid/mesh/tet_mesh.hpp>

#include <array>

namespace bcid::mesh {

/// Grid of nodes[0] x nodes[1] x nodes[2] nodes spanning [0, size] (m), corner at the origin.
/// Each hexahedral cell is split into six positively oriented tets around its main diagonal
/// (Kuhn subdivision), which conforms across cells. Node (i, j, k) has index
/// i + nx (j + ny k). Throws bcid::Error for fewer than 2 nodes along an axis or size <= 0.
TetMesh make_beam(const std::array<int, 3>& nodes, const Vec3& size);

/// The paper's beam: 6 x 6 x 30 nodes (1080 nodes, 4350 tets), 0.01 x 0.01 x 0.06 m.
TetMesh make_paper_beam();

}  // namespace bcid::mesh
