// The registration target prepared once, before any row is built: repaired (surfaces as other
// tools export them), aligned, oriented like the source, with its normals, the directions of its
// sharp features and where its data ends (open rims of a partial view, the edge of a cloud).
#pragma once

#include <bcid/core/log.hpp>
#include <bcid/core/types.hpp>
#include <bcid/mesh/repair_surface.hpp>
#include <bcid/mesh/surface_mesh.hpp>
#include <bcid/registration/rigid_alignment.hpp>
#include <bcid/registration/sharp_features.hpp>

#include <optional>
#include <string>
#include <vector>

namespace bcid::registration {

/// What to do with the target while preparing it.
struct TargetOptions {
    bool align = false;                ///< rigid alignment onto the source first
    AlignmentOptions alignment;        ///< its controls and warning threshold
    SharpFeatureOptions sharp;         ///< sharp features of a surface target
    Index normal_neighbours = 8;       ///< k of a point cloud's normal estimation
    /// With align: this alignment instead of a search (one of a search's tied poses, its
    /// transform the pose to apply); no warning about tied poses is given then.
    std::optional<AlignmentResult> given_alignment;
    /// Warn that the alignment took the smallest of several tied rotations (off when the caller
    /// chooses among them itself).
    bool warn_tied_poses = true;
};

/// The target ready for binding, in the source's frame.
struct PreparedTarget {
    MatX3 positions;   ///< (#P x 3) the target's points (m), aligned when asked
    MatX3i faces;      ///< (#F x 3) outward triangles; 0 rows for a point cloud
    MatX3 normals;     ///< (#P x 3) unit outward normals (the surface's, the file's or estimated)
    /// (#P) the normals of the triangles around each point (surfaces); empty for a cloud
    std::vector<std::vector<Vec3>> normal_cones;
    /// (#P) row directions of the points on sharp features (sharp_feature_directions); empty for
    /// smooth points and for every point of a cloud
    std::vector<std::vector<Vec3>> directions;
    /// (#P) 1 where the data ends: a vertex on the rim of a partial view (not of a small hole),
    /// or a point of a cloud on its rim; FE nodes that bind there are beyond the data, and these
    /// points are no control points (a sliding row at the edge of the data is ill-posed: it binds
    /// where the unobserved side begins)
    std::vector<char> rim;
    bool point_cloud = false;
    bool normals_estimated = false;       ///< a cloud's normals were estimated (none in the file)
    bool closed = false;                  ///< no rim
    double spacing = 0.0;                 ///< mean distance of a point to its nearest neighbour (m)
    std::optional<AlignmentResult> alignment;
    std::optional<mesh::SurfaceRepairReport> repair;  ///< what repair did (surfaces)
    std::vector<std::string> warnings;    ///< what was repaired, estimated or is doubtful

    [[nodiscard]] Index num_points() const { return positions.rows(); }
};

/// Prepares `target` (positions #P x 3, m; faces #F x 3 or none for a point cloud; normals
/// #P x 3 or none) named `name` for registration onto `source` (the source FE boundary at rest,
/// named source_name): repairs a surface (merges duplicates, orients consistently, keeps holes and
/// non-manifold edges as they are), aligns it if asked, orients open parts and estimated cloud
/// normals like the source, finds its rim and its sharp features. Warnings go to `logger` and
/// into the result. Throws bcid::Error naming the file for what cannot be used: non-finite
/// coordinates, too few points, no triangle left after repair, a target in other length units
/// or one that does not overlap the source (unless aligned).
PreparedTarget prepare_target(const mesh::SurfaceMesh& target, const MatX3& target_normals,
                              const std::string& name, const mesh::SurfaceMesh& source,
                              const std::string& source_name, const TargetOptions& options,
                              const Logger& logger = {});

/// Vertices (#V) of a surface (positions #V x 3, m; faces #F x 3) where its data ends: on a
/// chain of open edges (used by one triangle only) at least half the square root of the area
/// long. Shorter chains are holes, around which the data goes on.
std::vector<char> rim_vertices(const MatX3& positions, const MatX3i& faces);

/// Points of a cloud (#P x 3, m, unit normals #P x 3) on its rim: the directions to its k
/// nearest neighbours, projected on the tangent plane, leave a gap wider than `gap_deg`
/// degrees (inside a sampled surface they surround the point).
std::vector<char> cloud_rim(const MatX3& points, const MatX3& normals, Index neighbours = 12,
                            double gap_deg = 120.0);

}  // namespace bcid::registration
