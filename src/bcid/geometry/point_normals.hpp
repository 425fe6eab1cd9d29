// Normals of point clouds: PCA of the k nearest neighbours, made consistent by propagation
// along a minimum spanning tree of the k-NN graph weighted by 1 - |n_i . n_j| (Hoppe, DeRose,
// Duchamp, McDonald, Stuetzle, "Surface reconstruction from unorganized points", SIGGRAPH 1992,
// sec. 3.3), then one sign per connected component: outward, or agreeing with reference normals.
#pragma once

#include <bcid/core/types.hpp>

#include <vector>

namespace bcid::geometry {

/// Options of the normal estimation.
struct PointNormalOptions {
    /// k: neighbours of each point (besides itself) in its PCA plane fit and in the orientation
    /// graph (clamped to #P - 1). 12 fits a plane stably under moderate noise and stays local;
    /// raise it for noisy clouds, lower it where thin parts (two sides closer than the spacing)
    /// would be bridged.
    Index neighbours = 12;
};

/// Oriented point normals and the components of the k-NN graph they were oriented over.
struct PointNormals {
    MatX3 normals;         ///< (#P x 3) unit, consistent within each component
    VecXi component;       ///< (#P) component of the symmetric k-NN graph, numbered by first point
    Index components = 0;  ///< number of components
    /// Components signed point by point against the reference (the reference overload: the
    /// propagation had crossed a thin part), 0 otherwise.
    Index signed_per_point = 0;
};

/// Unit normals of points (#P x 3, m; #P >= 3, finite), each component signed outward: at the
/// point where a component reaches farthest in a direction d, its outward normal is d (the
/// tangent plane there supports the component), convex or not; the extreme points in 26
/// directions vote with n . d. Right for closed clouds and for a view of a convex-ish side;
/// for an open partial view prefer the reference overload. Cost O(#P k log #P).
PointNormals estimate_normals(const MatX3& points, const PointNormalOptions& options = {});

/// The same, each component signed so that most of its points agree (positive dot product)
/// with the normal of their nearest reference point: reference_points (#R x 3, m) and
/// reference_normals (#R x 3, unit, outward), e.g. the source FE surface's vertices and normals
/// after the rigid alignment. This orients an open partial view, whose side is not determined
/// by the points alone. A component where more than 5 % of the points whose reference is clear
/// (|n . r| > 0.5) still disagree with it after that sign has had the propagation cross a part
/// thinner than the spacing (a coarse cloud of a thin organ): its points are signed one by one,
/// by the reference where it is clear and by their neighbours' mean normal elsewhere (three
/// sweeps). Cost O((#P k + #R) log(#P + #R)).
PointNormals estimate_normals(const MatX3& points, const MatX3& reference_points,
                              const MatX3& reference_normals,
                              const PointNormalOptions& options = {});

/// Sign (+1 or -1) per component (#components) that makes most points of the component agree
/// with the normal of their nearest reference point; ties +1. points and normals (#P x 3),
/// component (#P, 0 .. components - 1). Serves surfaces too: face centroids, face normals and
/// SurfaceRepair::face_component orient the open components of a repaired target.
std::vector<int> reference_signs(const MatX3& points, const MatX3& normals, const VecXi& component,
                                 Index components, const MatX3& reference_points,
                                 const MatX3& reference_normals);

/// Given normals that contradict the cloud's own surface orientation.
struct NormalDisagreement {
    Index points = 0;                ///< #P examined
    std::vector<Index> disagreeing;  ///< points whose given normal opposes the estimated one
};

/// Checks given normals (#P x 3, unit) of points (#P x 3, m) without changing them: estimates
/// consistent normals, signs each component by the majority of the given normals, and lists the
/// points whose given normal has a negative dot product with the estimate (flipped input).
NormalDisagreement check_given_normals(const MatX3& points, const MatX3& normals,
                                       const PointNormalOptions& options = {});

}  // namespace bcid::geometry
