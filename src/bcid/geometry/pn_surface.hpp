// The curved PN surface over a triangle surface and its closest-point queries: the smooth
// target on which the registration slides its points (method.md, "Binding").
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/geometry/bvh.hpp>
#include <bcid/geometry/closest_point.hpp>
#include <bcid/geometry/pn_triangle.hpp>

#include <array>
#include <vector>

namespace bcid::geometry {

/// Shape of the surface: Pn, one curved PN triangle per face (default); Flat, the triangles.
enum class SurfaceKind { Pn, Flat };

/// Normal reported inside a face of a Pn surface. Cubic (default): the true normal of the cubic
/// patch; at a closest point inside a face q - q_s is parallel to it, so dot(q - q_s, n_s) is
/// the distance and the binding's normal constraint is exact to first order. PnQuadratic: the
/// PN quadratic normal field (Vlachos et al. 2001), continuous across edges but not normal to
/// the patch.
enum class NormalField { Cubic, PnQuadratic };

/// Where on its face a closest point lies: inside, on an edge (one weight 0) or on a vertex.
enum class Feature { Face, Edge, Vertex };

/// Options of a PnSurface.
struct PnSurfaceOptions {
    SurfaceKind kind = SurfaceKind::Pn;
    NormalField normal_field = NormalField::Cubic;
    PatchNewtonOptions newton;  ///< per-patch Newton controls
    /// > 0 (degrees): an edge whose two faces' normals differ by more is a crease, and each
    /// patch takes at its corners the normal of its own side (the angle-weighted normal of the
    /// faces reached around the vertex without crossing a crease), so that a surface with sharp
    /// edges keeps them instead of bulging over them. 0: one normal per vertex.
    double crease_angle_deg = 0.0;
};

/// Closest point q_s of a query q on the surface.
struct ClosestPoint {
    Index face = -1;                  ///< the triangle q_s lies on
    Vec3 barycentric;                 ///< (w0, w1, w2) weights of the face's p0, p1, p2, sum 1
    Vec3 point;                       ///< q_s (m)
    Vec3 normal;                      ///< unit outward normal at q_s (see PnSurface)
    double signed_distance = 0.0;     ///< |q - q_s| (m), > 0 outside (q on the normal side)
    Feature feature = Feature::Face;  ///< face, edge or vertex of `face`
};

/// Row J_i of the binding: q_s = sum_a weights.block<3, 3>(0, 3a) positions.row(vertices[a])^T.
struct MappingRow {
    std::array<int, 3> vertices{};  ///< the face's vertex indices into positions
    Eigen::Matrix<double, 3, 9> weights = Eigen::Matrix<double, 3, 9>::Zero();  ///< [W0 W1 W2]

    /// The mapped point J x (m) for positions (#V x 3, m).
    [[nodiscard]] Vec3 apply(const MatX3& positions) const;
};

/// A PN (or flat) surface over the faces of a mesh, with a BVH over its patches. The normal
/// at a closest point is the face's normal field inside a face, the normalised sum of the two
/// faces' normals on an edge shared by two faces, and the angle-weighted vertex normal on a
/// vertex (the pseudo-normals that make the distance sign exact on a closed flat surface).
class PnSurface {
public:
    /// Surface over positions (#V x 3, m) and faces (#F x 3, outward; closed or open); vertices
    /// used by no face are ignored. Throws bcid::Error naming the triangle for an index out of
    /// range, a repeated vertex, a non-finite coordinate or a zero-area triangle.
    PnSurface(const MatX3& positions, const MatX3i& faces, const PnSurfaceOptions& options = {});

    /// Follows moved nodes (#V x 3, m; same #V): recomputes the vertex normals and the patches
    /// and refits the tree (same topology, no rebuild). Throws like the constructor, and then
    /// leaves the surface unchanged.
    void update(const MatX3& positions);

    /// Closest point on the surface of q (m); throws bcid::Error if q is not finite. A face is
    /// skipped only if a lower bound on its patch's distance (its control-net box, then the
    /// flat triangle's distance less the patch's bulge) is no better than the best found, so
    /// the search is exact up to the patch Newton (closest_point_on_patch) on each candidate.
    [[nodiscard]] ClosestPoint closest_point(const Vec3& q) const;

    /// Closest point of q (m) among the faces whose flat unit normal n_f has n_f . normal >=
    /// min_cosine (compatible orientation, as in normal-compatible ICP); face = -1 if none is.
    [[nodiscard]] ClosestPoint closest_point(const Vec3& q, const Vec3& normal,
                                             double min_cosine) const;

    /// Closest points of the queries (#Q x 3, m), in parallel; the same as closest_point row by
    /// row, whatever the number of threads.
    [[nodiscard]] std::vector<ClosestPoint> closest_points(const MatX3& queries) const;
    /// The same with a normal per query (#Q x 3, unit): each restricted as closest_point(q,
    /// normal, min_cosine) does. Without normals (0 rows), unrestricted.
    [[nodiscard]] std::vector<ClosestPoint> closest_points(const MatX3& queries,
                                                           const MatX3& normals,
                                                           double min_cosine) const;

    /// Closest point of q (m) among the faces compatible with any of `normals` (unit): n_f . n
    /// >= min_cosine for at least one n. The normals of the faces around a point on a crease, a
    /// corner or a spike describe its orientation where one averaged normal does not; empty
    /// `normals`: unrestricted.
    [[nodiscard]] ClosestPoint closest_point(const Vec3& q, const std::vector<Vec3>& normals,
                                             double min_cosine) const;
    /// The same in parallel, one set of normals per query (#Q sets).
    [[nodiscard]] std::vector<ClosestPoint> closest_points(
        const MatX3& queries, const std::vector<std::vector<Vec3>>& normals, double min_cosine) const;

    /// The binding row J_i of a closest point, with the vertex normals held fixed: the PN
    /// control points are then linear in the three vertex positions (Flat: W_a = w_a I). The
    /// normals' own dependence on the positions and the sliding of the barycentric coordinates
    /// are not differentiated; both are caught up by re-binding after the next update().
    [[nodiscard]] MappingRow mapping_row(const ClosestPoint& closest) const;

    /// Position (m) on face `face` at barycentric weights w (sum 1).
    [[nodiscard]] Vec3 position(Index face, const Vec3& w) const;
    /// Unit normal field of face `face` at barycentric weights w (the face's own, without the
    /// edge and vertex averaging of closest_point).
    [[nodiscard]] Vec3 normal(Index face, const Vec3& w) const;

    /// Node positions (#V x 3, m).
    [[nodiscard]] const MatX3& positions() const { return m_positions; }
    /// Faces (#F x 3).
    [[nodiscard]] const MatX3i& faces() const { return m_faces; }
    /// Angle-weighted unit vertex normals (#V x 3; zero rows for vertices used by no face).
    [[nodiscard]] const MatX3& vertex_normals() const { return m_vertex_normals; }
    /// Neighbour face across the edge opposite local vertex k of `face` (where w_k = 0), or -1
    /// on an open or non-manifold edge.
    [[nodiscard]] int neighbour(Index face, int k) const {
        return m_neighbours[static_cast<size_t>(face)][static_cast<size_t>(k)];
    }
    /// The options the surface was built with.
    [[nodiscard]] const PnSurfaceOptions& options() const { return m_options; }
    /// Number of faces #F.
    [[nodiscard]] Index num_faces() const { return m_faces.rows(); }

private:
    template <typename Accept>
    [[nodiscard]] ClosestPoint closest_point_where(const Vec3& q, const Accept& accept) const;
    void recompute(const MatX3& positions);
    [[nodiscard]] Vec3 corner(Index face, int a) const;
    void compute_corner_normals();

    MatX3 m_positions;
    MatX3i m_faces;
    PnSurfaceOptions m_options;
    MatX3 m_vertex_normals;
    std::vector<Vec3> m_face_normals;
    std::vector<std::array<Vec3, 3>> m_corner_normals;  // Pn only: the normals its patch uses
    std::vector<PnPatch> m_patches;  // Pn only
    std::vector<double> m_bulge;     // Pn only: patch_bulge of each face (m)
    std::vector<Aabb> m_boxes;
    std::vector<std::array<int, 3>> m_neighbours;
    Bvh m_bvh;
};

}  // namespace bcid::geometry
