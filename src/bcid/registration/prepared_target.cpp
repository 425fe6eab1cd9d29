// Preparing the target: repair, alignment, orientation, normals, rim and sharp features.
#include <bcid/registration/prepared_target.hpp>

#include <bcid/core/error.hpp>
#include <bcid/geometry/pn_surface.hpp>
#include <bcid/geometry/point_normals.hpp>
#include <bcid/geometry/point_tree.hpp>
#include <bcid/geometry/vertex_normals.hpp>
#include <bcid/registration/rigid_icp.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

namespace bcid::registration {

namespace {

// Fewer points than this cannot hold a registration.
constexpr Index kMinimumPoints = 10;
// Components of the repaired target with fewer triangles than this, and under kStrayShare of
// them all, are stray fragments (fins on a non-manifold edge, specks): dropped.
constexpr Index kStrayFaces = 4;
constexpr double kStrayShare = 0.01;
// An open chain of edges shorter than this share of the square root of the target's area is a
// hole in the data (the data goes on around it), not where the data ends.
constexpr double kHoleShare = 0.5;
// A cloud whose unit normals average to less than this is taken to surround the organ (no rim).
constexpr double kClosedCloudMeanNormal = 0.25;
// A target whose size differs from the source's by more than this factor is in other units.
constexpr double kUnitRatio = 5.0;
// A target whose points lie on average further than this fraction of the source's size from
// the source surface does not overlap it.
constexpr double kOverlapFraction = 0.25;

void check_points(const MatX3& points, const std::string& name) {
    if (points.rows() < kMinimumPoints)
        fail("{}: {} points, too few to register onto (at least {})", name, points.rows(), kMinimumPoints);
    for (Index i = 0; i < points.rows(); ++i)
        if (!points.row(i).allFinite()) fail("{}: point {} has a non-finite coordinate", name, i);
}

void check_units(const MatX3& target, const mesh::SurfaceMesh& source, const std::string& name,
                 const std::string& source_name) {
    const double ds = bounding_box_diagonal(source.positions), dt = bounding_box_diagonal(target);
    const double ratio = dt / ds;
    if (ratio > kUnitRatio || ratio < 1.0 / kUnitRatio)
        fail("{}: the target is {:.3g} times the size of the source {} ({:.3g} m vs {:.3g} m): "
             "are they in different length units? (set the length unit of each)",
             name, ratio, source_name, dt, ds);
}

void check_overlap(const MatX3& target, const mesh::SurfaceMesh& source, const std::string& name,
                   const std::string& source_name) {
    geometry::PnSurfaceOptions flat;
    flat.kind = geometry::SurfaceKind::Flat;
    const geometry::PnSurface surface(source.positions, source.faces, flat);
    double mean = 0.0;
    for (const auto& cp : surface.closest_points(target)) mean += std::abs(cp.signed_distance);
    mean /= static_cast<double>(target.rows());
    const double ds = bounding_box_diagonal(source.positions);
    if (mean > kOverlapFraction * ds)
        fail("{}: the target does not overlap the source {} (mean distance {:.3g} m for a source "
             "of size {:.3g} m); align them first (align / --align) or check the frames",
             name, source_name, mean, ds);
}

double mean_spacing(const MatX3& points) {
    const geometry::PointTree tree(points);
    double sum = 0.0;
    for (Index i = 0; i < points.rows(); ++i) {
        const std::vector<Index> near = tree.nearest(points.row(i).transpose(), 2);
        if (near.size() == 2) sum += (points.row(near[1]) - points.row(i)).norm();
    }
    return sum / static_cast<double>(points.rows());
}

// Reverses the open components of a repaired surface that face the other way than the source.
Index orient_open_components(const mesh::SurfaceRepair& repair, MatX3i& faces, const mesh::SurfaceMesh& source) {
    const Index nc = static_cast<Index>(repair.components.size());
    const bool any_open = std::any_of(repair.components.begin(), repair.components.end(),
                                      [](const mesh::SurfaceComponent& c) { return !c.closed; });
    if (!any_open) return 0;
    const MatX3& x = repair.surface.positions;
    MatX3 centroids(faces.rows(), 3), normals(faces.rows(), 3);
    for (Index f = 0; f < faces.rows(); ++f) {
        const Vec3 p0 = x.row(faces(f, 0)), p1 = x.row(faces(f, 1)), p2 = x.row(faces(f, 2));
        centroids.row(f) = ((p0 + p1 + p2) / 3.0).transpose();
        normals.row(f) = geometry::face_normal(p0, p1, p2).transpose();
    }
    const std::vector<int> signs = geometry::reference_signs(centroids, normals, repair.face_component, nc,
                                                             source.positions,
                                                             geometry::vertex_normals(source.positions, source.faces));
    Index flipped = 0;
    for (Index f = 0; f < faces.rows(); ++f) {
        const Index c = repair.face_component[f];
        if (repair.components[static_cast<size_t>(c)].closed || signs[static_cast<size_t>(c)] > 0) continue;
        std::swap(faces(f, 1), faces(f, 2));
        ++flipped;
    }
    return flipped;
}

// Drops the stray components of a repaired surface (see kStrayFaces) and the vertices only they
// used; returns how many triangles were dropped.
Index drop_stray_components(mesh::SurfaceRepair& repair) {
    const MatX3i& faces = repair.surface.faces;
    const Index total = faces.rows();
    std::vector<char> stray(repair.components.size(), 0);
    for (size_t c = 0; c < repair.components.size(); ++c)
        stray[c] = repair.components[c].faces < kStrayFaces &&
                   static_cast<double>(repair.components[c].faces) < kStrayShare * static_cast<double>(total);
    std::vector<Index> kept;
    for (Index f = 0; f < total; ++f)
        if (!stray[static_cast<size_t>(repair.face_component[f])]) kept.push_back(f);
    const Index dropped = total - static_cast<Index>(kept.size());
    if (dropped == 0 || kept.empty()) return 0;
    // Renumber the vertices the kept triangles use, in their order.
    VecXi renumber = VecXi::Constant(repair.surface.positions.rows(), -1);
    Index used = 0;
    for (const Index f : kept)
        for (int k = 0; k < 3; ++k)
            if (renumber[faces(f, k)] < 0) renumber[faces(f, k)] = 0;
    for (Index v = 0; v < renumber.size(); ++v)
        if (renumber[v] == 0) renumber[v] = used++;
    MatX3 positions(used, 3);
    for (Index v = 0; v < renumber.size(); ++v)
        if (renumber[v] >= 0) positions.row(renumber[v]) = repair.surface.positions.row(v);
    MatX3i new_faces(static_cast<Index>(kept.size()), 3);
    VecXi component(static_cast<Index>(kept.size()));
    for (size_t k = 0; k < kept.size(); ++k) {
        for (int a = 0; a < 3; ++a) new_faces(static_cast<Index>(k), a) = renumber[faces(kept[k], a)];
        component[static_cast<Index>(k)] = repair.face_component[kept[k]];
    }
    repair.surface = mesh::SurfaceMesh{positions, new_faces};
    repair.face_component = component;
    return dropped;
}

// The source surface's vertices and vertex normals moved rigidly onto the points (the inverse of
// the local ICP that takes the points onto it, from where they are): the reference that orients a
// cloud's estimated normals, nearer to each point than the source where it lies.
std::pair<MatX3, MatX3> source_moved_onto(const MatX3& points, const mesh::SurfaceMesh& source) {
    geometry::PnSurfaceOptions flat;
    flat.kind = geometry::SurfaceKind::Flat;
    const geometry::PnSurface surface(source.positions, source.faces, flat);
    const RigidTransform onto = refine_rigidly(points, surface, RigidTransform{}, bounding_box_diagonal(source.positions))
                                    .transform.inverse();
    return {onto.apply(source.positions),
            geometry::vertex_normals(source.positions, source.faces) * onto.rotation.transpose()};
}

// Propagating one orientation across a sharp crease of a cloud can leave a few normals inward.
// A normal that points against both the mean normal of its neighbours and the nearest reference
// vertex normal (the source moved onto the points) is turned; returns how many.
Index repair_normal_signs(const MatX3& points, MatX3& normals, const MatX3& reference_points,
                          const MatX3& reference_normals, Index neighbours) {
    const geometry::PointTree tree(points), reference(reference_points);
    const MatX3 given = normals;
    Index turned = 0;
    for (Index i = 0; i < points.rows(); ++i) {
        const Vec3 n = given.row(i), p = points.row(i);
        Vec3 mean = Vec3::Zero();
        for (const Index j : tree.nearest(p, neighbours + 1))
            if (j != i) mean += given.row(j).transpose();
        const Vec3 r = reference_normals.row(reference.nearest(p));
        if (n.dot(mean) < 0.0 && n.dot(r) < 0.0) {
            normals.row(i) = -n.transpose();
            ++turned;
        }
    }
    return turned;
}

}  // namespace

std::vector<char> rim_vertices(const MatX3& positions, const MatX3i& faces) {
    std::map<std::pair<Index, Index>, int> uses;
    double area = 0.0;
    for (Index f = 0; f < faces.rows(); ++f) {
        const Vec3 p0 = positions.row(faces(f, 0));
        area += 0.5 * (Vec3(positions.row(faces(f, 1))) - p0).cross(Vec3(positions.row(faces(f, 2))) - p0).norm();
        for (int k = 0; k < 3; ++k) {
            const Index a = faces(f, k), b = faces(f, (k + 1) % 3);
            ++uses[{std::min(a, b), std::max(a, b)}];
        }
    }
    // The open edges, grouped into connected chains (union-find over their vertices).
    const Index nv = positions.rows();
    std::vector<Index> parent(static_cast<size_t>(nv));
    for (Index v = 0; v < nv; ++v) parent[static_cast<size_t>(v)] = v;
    const auto find = [&](Index v) {
        while (parent[static_cast<size_t>(v)] != v) v = parent[static_cast<size_t>(v)] = parent[static_cast<size_t>(parent[static_cast<size_t>(v)])];
        return v;
    };
    std::vector<std::pair<Index, Index>> open;
    for (const auto& [edge, count] : uses)
        if (count == 1) {
            open.push_back(edge);
            parent[static_cast<size_t>(find(edge.first))] = find(edge.second);
        }
    std::map<Index, double> perimeter;
    for (const auto& [a, b] : open) perimeter[find(a)] += (positions.row(a) - positions.row(b)).norm();
    // A chain shorter than kHoleShare of the square root of the area is a hole in the data; a
    // longer one is where the data ends.
    std::vector<char> rim(static_cast<size_t>(nv), 0);
    for (const auto& [a, b] : open)
        if (perimeter[find(a)] >= kHoleShare * std::sqrt(area)) rim[static_cast<size_t>(a)] = rim[static_cast<size_t>(b)] = 1;
    return rim;
}

std::vector<char> cloud_rim(const MatX3& points, const MatX3& normals, Index neighbours, double gap_deg) {
    const geometry::PointTree tree(points);
    std::vector<char> rim(static_cast<size_t>(points.rows()), 0);
    const double gap_limit = gap_deg * std::numbers::pi / 180.0;
    for (Index i = 0; i < points.rows(); ++i) {
        const Vec3 p = points.row(i), n = normals.row(i);
        const Vec3 e1 = n.unitOrthogonal(), e2 = n.cross(e1);
        std::vector<double> angles;
        for (const Index j : tree.nearest(p, neighbours + 1)) {
            if (j == i) continue;
            const Vec3 d = Vec3(points.row(j)) - p;
            angles.push_back(std::atan2(d.dot(e2), d.dot(e1)));
        }
        if (angles.size() < 3) {
            rim[static_cast<size_t>(i)] = 1;
            continue;
        }
        std::sort(angles.begin(), angles.end());
        double gap = angles.front() + 2.0 * std::numbers::pi - angles.back();
        for (size_t k = 1; k < angles.size(); ++k) gap = std::max(gap, angles[k] - angles[k - 1]);
        rim[static_cast<size_t>(i)] = gap > gap_limit ? 1 : 0;
    }
    return rim;
}

PreparedTarget prepare_target(const mesh::SurfaceMesh& target, const MatX3& target_normals,
                              const std::string& name, const mesh::SurfaceMesh& source,
                              const std::string& source_name, const TargetOptions& options,
                              const Logger& logger) {
    PreparedTarget out;
    const auto warn = [&](const std::string& message) {
        logger.warn("{}: {}", name, message);
        out.warnings.push_back(message);
    };
    check_points(target.positions, name);
    out.point_cloud = target.faces.rows() == 0;
    MatX3 given_normals = target_normals;
    std::optional<mesh::SurfaceRepair> repair;
    if (out.point_cloud) {
        out.positions = target.positions;
        if (given_normals.rows() != 0 && given_normals.rows() != target.positions.rows())
            fail("{}: {} normals for {} points", name, given_normals.rows(), target.positions.rows());
    } else {
        mesh::check_surface(target, name);
        repair = mesh::repair_surface(target);
        if (repair->surface.faces.rows() == 0) fail("{}: no usable triangle (all degenerate)", name);
        const Index stray = drop_stray_components(*repair);
        const mesh::SurfaceRepairReport& report = repair->report;
        const bool inside_out = report.closed && report.flipped_triangles == repair->surface.faces.rows();
        const std::string done = mesh::describe(report);
        if (inside_out) warn("its triangles face inwards (a closed surface with negative volume): turned outwards");
        else if (!done.empty()) warn(done);
        if (stray > 0)
            warn(fmt::format("dropped {} stray triangles (parts of fewer than {} triangles, as fins on "
                             "non-manifold edges leave)", stray, kStrayFaces));
        out.positions = repair->surface.positions;
        out.faces = repair->surface.faces;
        out.repair = repair->report;
        check_points(out.positions, name);
    }
    check_units(out.positions, source, name, source_name);
    if (options.align) {
        const AlignmentResult& a = *(out.alignment = options.given_alignment
                                                         ? *options.given_alignment
                                                         : align_rigidly(out.positions, source, options.alignment));
        out.positions = a.transform.apply(out.positions);
        if (given_normals.rows()) given_normals = given_normals * a.transform.rotation.transpose();
        logger.info("rigid alignment: RMS distance {:.3e} m -> {:.3e} m, rotation {:.1f} deg, best of {} starts, "
                    "{} ICP iterations", a.initial_rms_distance, a.rms_distance, a.angle_deg, a.starts, a.iterations);
        if (a.deformed && a.converged)
            warn(fmt::format("rigid alignment far from the target as a whole: RMS distance {:.3e} m is {:.2f} % of the "
                             "source's size {:.3e} m (warning above {:.2f} %), so the pose that fits the closest "
                             "{:.0f} % of the points was taken ({:.3e} m RMS there, {:.3e} m at the least-squares "
                             "pose): a deformed target, whose part that did not move now lies on the source; check "
                             "the target's frame if it is not",
                             a.rms_distance, 100.0 * a.rms_distance / a.size, a.size,
                             100.0 * options.alignment.warn_rms_fraction, 100.0 * options.alignment.deformed_keep_fraction,
                             a.deformed_trimmed_rms, a.least_squares_trimmed_rms));
        else if (a.far || !a.converged)
            warn(fmt::format("rigid alignment {}: RMS distance {:.3e} m is {:.2f} % of the source's size {:.3e} m "
                             "(warning above {:.2f} %); check the target's frame",
                             a.converged ? "far from the target" : "at its cap", a.rms_distance,
                             100.0 * a.rms_distance / a.size, a.size, 100.0 * options.alignment.warn_rms_fraction));
        if (a.tied_poses > 1 && options.warn_tied_poses && !options.given_alignment)
            warn(fmt::format("rigid alignment: {} poses fit as well (a symmetric shape); took the smallest rotation",
                             a.tied_poses));
    }
    check_overlap(out.positions, source, name, source_name);

    if (out.point_cloud) {
        if (given_normals.rows()) {
            out.normals = given_normals.rowwise().normalized();
            // A normal is doubtful when it points into the source's surface moved rigidly onto
            // the cloud (against the nearest vertex normal there). The orientation a normal's
            // neighbours agree on (geometry::check_given_normals) is no test on a coarse cloud:
            // the coarse liver's vertices with their own surface's normals disagree with it at 63
            // of 140 points, a thin ellipsoid's at 80 of 162, and none of either points into
            // the source; nor on a cloud reversed as a whole, on which its neighbours agree.
            const auto [reference, reference_normals] = source_moved_onto(out.positions, source);
            const geometry::PointTree tree(reference);
            Index inward = 0;
            for (Index i = 0; i < out.positions.rows(); ++i)
                inward += out.normals.row(i).dot(reference_normals.row(tree.nearest(out.positions.row(i)))) < 0.0;
            if (inward > 0)
                warn(fmt::format("{} of its {} given normals point into the source's surface (moved rigidly onto the "
                                 "cloud): {}; they are used as given",
                                 inward, out.positions.rows(),
                                 2 * inward > out.positions.rows() ? "inward normals?" : "check their signs"));
        } else {
            geometry::PointNormalOptions o;
            o.neighbours = options.normal_neighbours;
            const auto [reference, reference_normals] = source_moved_onto(out.positions, source);
            const geometry::PointNormals estimate = geometry::estimate_normals(out.positions, reference,
                                                                               reference_normals, o);
            out.normals = estimate.normals;
            out.normals_estimated = true;
            if (estimate.signed_per_point > 0)
                logger.info("{}: the orientation of its normals crossed a part thinner than its spacing; signed point "
                            "by point against the source there", name);
            const Index turned = repair_normal_signs(out.positions, out.normals, reference, reference_normals,
                                                     options.normal_neighbours);
            if (turned > 0)
                logger.info("{}: {} estimated normals pointed against both their neighbours and the source: turned",
                            name, turned);
            logger.info("{}: a point cloud without normals: normals estimated from {} neighbours, oriented like the source",
                        name, o.neighbours);
        }
        // A cloud all around the organ has normals in every direction (their mean nearly
        // vanishes) and no rim; a view of one side has a mean normal towards the viewer, and its
        // rim is where its neighbours leave a gap. (On a coarse closed cloud the gap test alone
        // finds rims that are not there.)
        const double mean_normal = out.normals.colwise().mean().norm();
        if (mean_normal < kClosedCloudMeanNormal) out.rim.assign(static_cast<size_t>(out.positions.rows()), 0);
        else out.rim = cloud_rim(out.positions, out.normals, options.normal_neighbours);
        out.directions.assign(static_cast<size_t>(out.positions.rows()), {});
    } else {
        const Index flipped = orient_open_components(*repair, out.faces, source);
        if (flipped > 0) warn(fmt::format("{} triangles of its open parts faced away from the source: turned", flipped));
        const mesh::SurfaceMesh surface{out.positions, out.faces};
        out.normals = geometry::vertex_normals(out.positions, out.faces);
        out.normal_cones = geometry::incident_face_normals(out.positions, out.faces);
        out.directions = sharp_feature_directions(surface, options.sharp);
        out.rim = rim_vertices(out.positions, out.faces);
    }
    out.closed = std::none_of(out.rim.begin(), out.rim.end(), [](char c) { return c != 0; });
    out.spacing = mean_spacing(out.positions);
    return out;
}

}  // namespace bcid::registration
