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
    /// A vertex is sharp when two of its incident face normals differ by more than this angle
    /// (degrees): the dihedral angle of the surface there departs from flat by that much.
    double angle_deg = 45.0;
};

/// Per target vertex, the directions (unit, world frame) of its constraint rows; empty for a
/// smooth vertex, which takes one row along the PN normal where it binds. Incident faces are
/// grouped into clusters whose normals lie within angle_deg of the cluster's area-weighted
/// mean; a vertex with more than one cluster is sharp. With FaceNormals, a vertex with more than
/// three clusters is held (x, y, z), since three directions already pin it.
std::vector<std::vector<Vec3>> sharp_feature_directions(const mesh::SurfaceMesh& target,
                                                        const SharpFeatureOptions& options);

}  // namespace bcid::registration
