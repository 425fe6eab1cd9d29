// Row building for the registration's phases.
#include <bcid/registration/row_builder.hpp>

#include <bcid/geometry/vertex_normals.hpp>

#include <algorithm>
#include <iterator>
#include <cmath>
#include <numbers>

namespace bcid::registration {

namespace {

// FE creases count from this fraction of the target's sharp angle, so that a target crease
// whose dihedral angle grew past the threshold in the deformation still finds the FE crease it
// came from.
constexpr double kFeatureHysteresis = 0.8;

// Where the target has a rim, a node whose compatible match is this many point spacings further
// than its nearest target point is beyond the data (a wrong-side match across the body).
constexpr double kBeyondSpacings = 2.0;
// A cloud point this close to an FE sharp edge or corner (a fraction of the cloud's spacing)
// lies on that feature.
constexpr double kOnFeatureFraction = 0.15;
// On a feature whose sectors meet at a right angle or sharper (an end face's rim), the reach is
// wider: a cloud point there stays off the FE surface by more than on a blunt crease.
constexpr double kOnSharpFeatureFraction = 0.5;
constexpr double kSharpFeatureCosine = 0.1;  // cos 84 degrees

// The unit normals of the sectors of faces around a node or an edge: the faces' normals (#F
// unit, of the faces given) grouped greedily, a face joining the first group whose mean is
// within the sharp angle (cosine), each group's mean normalised.
std::vector<Vec3> sector_normals(const std::vector<Vec3>& normals, double sharp_cosine) {
    std::vector<Vec3> sums;
    for (const Vec3& n : normals) {
        bool joined = false;
        for (Vec3& s : sums)
            if (s.normalized().dot(n) >= sharp_cosine) {
                s += n;
                joined = true;
                break;
            }
        if (!joined) sums.push_back(n);
    }
    for (Vec3& s : sums) s.normalize();
    return sums;
}

geometry::PnSurfaceOptions surface_of_kind(geometry::SurfaceKind kind) {
    geometry::PnSurfaceOptions o;
    o.kind = kind;
    return o;
}

}  // namespace

RowBuilder::RowBuilder(const MatX3& rest_positions, const MatX3i& boundary_faces, const VecXi& boundary_nodes,
                       const PreparedTarget& target, const ControlPoints& points, const RowOptions& options,
                       const Logger& logger)
    : m_target(target), m_points(points), m_options(options), m_logger(logger), m_boundary_faces(boundary_faces),
      m_rest(rest_positions), m_surface_nodes(boundary_nodes.data(), boundary_nodes.data() + boundary_nodes.size()),
      m_num_dofs(3 * rest_positions.rows()),
      m_fe(rest_positions, boundary_faces, surface_of_kind(options.fe_surface)),
      m_features(mesh_features(rest_positions, boundary_faces, kFeatureHysteresis * options.sharp.angle_deg)),
      m_sharp_cosine(std::cos(options.sharp.angle_deg * std::numbers::pi / 180.0)) {
    // The approach binds onto the target as given (flat triangles), so that its sharp features
    // stay sharp; a cloud is searched by a k-d tree.
    if (target.point_cloud) m_cloud = std::make_unique<geometry::PointTree>(target.positions);
    else m_target_flat.emplace(target.positions, target.faces, surface_of_kind(geometry::SurfaceKind::Flat));
    // Held nodes are held, not slid: no approach row, never an uncovered node.
    if (!m_options.held_nodes.empty()) {
        m_held.assign(static_cast<size_t>(rest_positions.rows()), 0);
        for (const Index v : m_options.held_nodes) m_held[static_cast<size_t>(v)] = 1;
        m_free_surface_nodes = m_surface_nodes;
        std::erase_if(m_free_surface_nodes, [&](Index v) { return m_held[static_cast<size_t>(v)] != 0; });
        m_holding = m_options.hold_from_start;
    }
}

void RowBuilder::drop_rows_on_held(Binding& b) const {
    // A row on held nodes (a point bound where its weights lie on held nodes: on a held face,
    // edge or node, or on a feature between held nodes) would repeat the holds, or contradict
    // them by the target's noise; one whose free nodes carry under 1 % of its weight would
    // move them by a hundred times its gap. Both are dropped at this binding.
    std::vector<char> keep(static_cast<size_t>(b.rows.size()), 1);
    bool any = false;
    constexpr double kLeastFreeWeight = 0.01;
    for (size_t r = 0; r < b.row_info.size(); ++r) {
        double total = 0.0, free = 0.0;
        for (SparseRowMatrix::InnerIterator it(b.rows.jacobian, static_cast<Index>(r)); it; ++it) {
            total += std::abs(it.value());
            if (!m_held[static_cast<size_t>(it.col() / 3)]) free += std::abs(it.value());
        }
        if (free < kLeastFreeWeight * total) {
            keep[r] = 0;
            any = true;
        }
    }
    if (!any) return;
    const std::vector<char> had = b.active;
    std::vector<BindingRow> info;
    std::fill(b.active.begin(), b.active.end(), 0);
    for (size_t r = 0; r < b.row_info.size(); ++r)
        if (keep[r]) {
            info.push_back(b.row_info[r]);
            b.active[static_cast<size_t>(b.row_info[r].control_point)] = 1;
        }
    b.row_info = std::move(info);
    b.rows = constraints::select_rows(b.rows, keep);
    for (size_t i = 0; i < had.size(); ++i) m_held_dropped += had[i] && !b.active[i];
}

constraints::ConstraintSet RowBuilder::with_held(constraints::ConstraintSet set, const MatX3& x,
                                                 double compliance) const {
    if (!m_holding) return set;
    constraints::ConstraintSetBuilder b(m_num_dofs);
    for (const Index v : m_options.held_nodes)
        for (int a = 0; a < 3; ++a)
            b.add_node_row(v, Vec3::Unit(a), x(v, a) - m_rest(v, a), constraints::ConstraintKind::Bilateral, compliance);
    return constraints::concatenate(set, b.build());
}

RowBuilder::~RowBuilder() = default;

constraints::ConstraintSet RowBuilder::limited(const Binding& b, const char* phase, bool nodes_bound,
                                               const std::vector<Index>* nodes) const {
    constraints::ConstraintSet set = b.rows;
    if (m_logger.enabled() && set.size() > 0) {
        // At debug level, the row with the largest gap and where it is bound.
        Index worst = 0;
        set.violation.cwiseAbs().maxCoeff(&worst);
        const BindingRow& r = b.row_info[static_cast<size_t>(worst)];
        const geometry::ClosestPoint& cp = b.closest[static_cast<size_t>(r.control_point)];
        const std::string where =
            nodes_bound ? fmt::format("node {} (bound to target {} {}", (*nodes)[static_cast<size_t>(r.control_point)],
                                      m_target.point_cloud ? "point" : "face", cp.face)
                        : fmt::format("control point {} ({} directions; bound to FE face {}", r.control_point,
                                      m_points.directions[static_cast<size_t>(r.control_point)].size(), cp.face);
        m_logger.debug("{}: largest gap {:.3e} m at {}, {})", phase, set.violation[worst], where,
                       cp.feature == geometry::Feature::Face   ? "inside"
                       : cp.feature == geometry::Feature::Edge ? "edge"
                                                               : "vertex");
    }
    // Each row corrects at most max_correction per Newton step, so that the surface approaches
    // the target through several re-bindings.
    for (Index i = 0; i < set.size(); ++i)
        set.violation[i] = std::clamp(set.violation[i], -m_options.max_correction, m_options.max_correction);
    return set;
}

constraints::ConstraintSet RowBuilder::target_to_mesh(const MatX3& x, double compliance) {
    m_fe.update(x);
    m_binding = bind_control_points(m_fe, m_points, m_num_dofs, m_options.mode, compliance,
                                    m_options.min_normal_cosine, m_options.max_correction,
                                    m_options.use_fe_features ? &m_features : nullptr);
    m_held_dropped = 0;
    if (m_holding) drop_rows_on_held(m_binding);
    return with_held(limited(m_binding, "exact", false, nullptr), x, compliance);
}

Binding RowBuilder::bind_nodes(const MatX3& x, double compliance, const std::vector<Index>& nodes, bool curved) const {
    const auto cones = geometry::incident_face_normals(x, m_boundary_faces);
    std::vector<std::vector<Vec3>> normals(nodes.size());
    for (size_t k = 0; k < nodes.size(); ++k) normals[k] = cones[static_cast<size_t>(nodes[k])];
    if (m_cloud)
        return bind_mesh_nodes_to_points(*m_cloud, m_target.positions, m_target.normals, m_target.rim, x, nodes,
                                         normals, m_num_dofs, compliance, m_options.min_normal_cosine,
                                         kBeyondSpacings * m_target.spacing);
    if (curved && !m_target_curved) {
        // The target's PN surface, sharp where the target is: the flat triangles of a coarse
        // target are chords of the organ's curved surface.
        geometry::PnSurfaceOptions o;
        o.crease_angle_deg = m_options.sharp.angle_deg;
        m_target_curved.emplace(m_target.positions, m_target.faces, o);
    }
    return bind_mesh_nodes(curved ? *m_target_curved : *m_target_flat, x, nodes, normals, m_num_dofs, compliance,
                           m_options.min_normal_cosine, m_target.directions, m_sharp_cosine, &m_target.rim,
                           kBeyondSpacings * m_target.spacing);
}

constraints::ConstraintSet RowBuilder::mesh_to_target(const MatX3& x, double compliance) {
    const std::vector<Index>& nodes = m_holding ? m_free_surface_nodes : m_surface_nodes;
    return with_held(limited(bind_nodes(x, compliance, nodes, false), "approach", true, &nodes), x, compliance);
}

double RowBuilder::approach_merit(const MatX3& x, double compliance) const {
    const Binding b = bind_nodes(x, compliance, m_holding ? m_free_surface_nodes : m_surface_nodes, false);
    return 0.5 * b.rows.violation.squaredNorm() / compliance;
}

void RowBuilder::cloud_directions_from_fe(const MatX3& x) {
    // A cloud has no faces to tell its sharp features, but the FE surface has creases where the
    // organ has them: a point that lies on an FE crease or corner at the first exact binding
    // (after the approach) takes the normals of the FE sectors there as its rows' directions,
    // held from then on as a surface target's are.
    m_cloud_directions_done = true;
    if (!m_target.point_cloud) return;
    if (m_target.normals_estimated) {
        // Normals estimated from the cloud alone are rough where it bends (its neighbourhoods
        // straddle creases); after the approach the FE surface lies on the cloud, and its normal
        // where each point is nearest is the better estimate.
        m_fe.update(x);
        const std::vector<geometry::ClosestPoint> cps = m_fe.closest_points(m_points.positions);
        for (Index i = 0; i < m_points.positions.rows(); ++i)
            if (cps[static_cast<size_t>(i)].face >= 0) m_points.normals.row(i) = cps[static_cast<size_t>(i)].normal.transpose();
        m_logger.info("the cloud's estimated normals are replaced by the FE surface's where its points are nearest");
    }
    if (m_options.sharp.rule == SharpRule::VertexNormal || m_features.edges.empty()) return;
    const std::vector<Vec3> face_normals = geometry::face_normals(x, m_boundary_faces);
    std::vector<std::vector<Index>> faces_of(static_cast<size_t>(m_num_dofs / 3));
    for (Index f = 0; f < m_boundary_faces.rows(); ++f)
        for (int a = 0; a < 3; ++a) faces_of[static_cast<size_t>(m_boundary_faces(f, a))].push_back(f);
    const double near = kOnFeatureFraction * m_target.spacing;
    const double wide = kOnSharpFeatureFraction * m_target.spacing;
    for (Index i = 0; i < m_points.positions.rows(); ++i) {
        const Vec3 q = m_points.positions.row(i);
        std::vector<Vec3> around;
        const Index corner = closest_corner(m_features, x, q);
        std::array<Index, 2> edge{};
        double t = 0.0;
        double distance = 0.0;
        if (corner >= 0 && (distance = (Vec3(x.row(corner)) - q).norm()) <= wide) {
            for (const Index f : faces_of[static_cast<size_t>(corner)]) around.push_back(face_normals[static_cast<size_t>(f)]);
        } else if (closest_on_edges(m_features, x, q, edge, t) &&
                   (distance = ((1.0 - t) * Vec3(x.row(edge[0])) + t * Vec3(x.row(edge[1])) - q).norm()) <= wide) {
            for (const Index f : faces_of[static_cast<size_t>(edge[0])])
                for (int a = 0; a < 3; ++a)
                    if (m_boundary_faces(f, a) == edge[1]) around.push_back(face_normals[static_cast<size_t>(f)]);
        }
        if (around.empty()) continue;
        std::vector<Vec3> dirs = sector_normals(around, m_sharp_cosine);
        if (dirs.size() < 2) continue;
        if (distance > near) {
            double sharpest = 1.0;
            for (size_t a = 0; a < dirs.size(); ++a)
                for (size_t b = a + 1; b < dirs.size(); ++b) sharpest = std::min(sharpest, dirs[a].dot(dirs[b]));
            if (sharpest > kSharpFeatureCosine) continue;
        }
        if (dirs.size() > 3 || m_options.sharp.rule == SharpRule::Hold) dirs = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
        m_points.directions[static_cast<size_t>(i)] = dirs;
        ++m_cloud_sharp;
    }
    if (m_cloud_sharp > 0)
        m_logger.info("{} points of the cloud lie on the FE surface's sharp features: rows along its sectors' normals there",
                      m_cloud_sharp);
}

constraints::ConstraintSet RowBuilder::covered(const MatX3& x, double compliance) {
    if (!m_cloud_directions_done) cloud_directions_from_fe(x);
    constraints::ConstraintSet set = target_to_mesh(x, compliance);
    m_fill_rows = 0;
    // Not for a point cloud: each of its points is a control point already, so a node no point
    // binds near is unobserved (free), and a row sliding it onto its nearest point would use
    // that point a second time, in a row that contradicts the point's own wherever the point is
    // bound away from the node (the SOFA liver indented 30 %, its vertices as the target: the
    // indented node's point bound 5.7 mm off and the node filled onto another point kept the
    // rows from meeting by 0.6 mm; liver2 at 100 Pa as a cloud did not converge).
    if (!m_options.fill_uncovered_nodes || m_target.point_cloud) return set;
    if (!m_uncovered) {
        // A target coarser than the FE surface leaves FE surface nodes that no control point
        // binds near (none on their incident faces): free to slip, they slide onto the target
        // too. Chosen once, at the first exact binding: re-chosen at every re-binding, nodes
        // would flip in and out of the set as points slide.
        std::vector<char> covered(static_cast<size_t>(m_num_dofs / 3), 0);
        for (size_t i = 0; i < m_binding.closest.size(); ++i)
            if (m_binding.active[i] && m_binding.closest[i].face >= 0)
                for (int a = 0; a < 3; ++a)
                    covered[static_cast<size_t>(m_boundary_faces(m_binding.closest[i].face, a))] = 1;
        m_uncovered.emplace();
        for (const Index v : m_surface_nodes)
            if (!covered[static_cast<size_t>(v)] && !(m_holding && m_held[static_cast<size_t>(v)]))
                m_uncovered->push_back(v);
        if (!m_uncovered->empty())
            m_logger.info("{} FE surface nodes with no control point near them slide onto the target too",
                          m_uncovered->size());
    }
    // Held nodes chosen as uncovered before the holds began (the regularised passes) are held.
    std::vector<Index> unheld;
    if (m_holding)
        std::copy_if(m_uncovered->begin(), m_uncovered->end(), std::back_inserter(unheld),
                     [&](Index v) { return m_held[static_cast<size_t>(v)] == 0; });
    const std::vector<Index>& fill_nodes = m_holding ? unheld : *m_uncovered;
    if (fill_nodes.empty()) return set;
    const constraints::ConstraintSet fill =
        limited(bind_nodes(x, compliance, fill_nodes, true), "uncovered nodes", true, &fill_nodes);
    m_fill_rows = fill.size();
    return constraints::concatenate(set, fill);
}

}  // namespace bcid::registration
