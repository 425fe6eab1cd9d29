// Sharp features of the target surface and the directions along which control points there
// are constrained (sliding alone lets material slip along sharp edges; see README).
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/mesh/surface_mesh.hpp>

#include <string>
#include <vector>

namespace bcid::registration {

/// What a control point on a sharp feature is held by. VertexNormal: nothing special, one row
/// along the PN normal of its binding, like everywhere. FaceNormals (default): one row per
/// distinct incident face normal (two on an edge, three on a corner: the point cannot slip
/// along the edge). Hold: three rows (x, y, z) at every sharp vertex.
enum class SharpRule { VertexNormal, FaceNormals, Hold };

/// Parses "vertex_normal", "face_normals" or "hold"; throws bcid::Error otherwise.
SharpRule parse_sharp_rule(const std::string& text);
/// The name parse_sharp_rule reads.
std::string to_string(SharpRule rule);

/// Options of the sharp-feature rule.
struct SharpFeatureOptions {
    SharpRule rule = SharpRule::FaceNormals;
    /// An edge is sharp when the normals of its two faces differ by more than this angle
    /// (degrees): the dihedral angle of the surface there departs from flat by that much.
    double angle_deg = 45.0;
};

/// Per target vertex, the directions (unit, world frame) of its constraint rows; empty for a
/// smooth vertex, which takes one row along the PN normal where it binds. The faces around a
/// vertex are split into sectors by its sharp edges (the same edges mesh_features finds on the
/// FE surface); a vertex with two or more sectors is sharp and gets each sector's area-weighted
/// normal. With FaceNormals, a vertex with more than three sectors is held (x, y, z), since
/// three directions already pin it. A curved fan without sharp edges stays smooth, however far
/// its normals spread.
std::vector<std::vector<Vec3>> sharp_feature_directions(const mesh::SurfaceMesh& target,
                                                        const SharpFeatureOptions& options);

}  // namespace bcid::registration
