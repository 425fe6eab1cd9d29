// The registration's constraint rows at a state: the target's points sliding on the FE surface
// (the paper's rows), the FE surface nodes sliding onto the target (the approach, and the FE
// nodes that no control point covers), each row correcting at most a given gap per step.
#pragma once

#include <bcid/constraints/constraint_set.hpp>
#include <bcid/core/log.hpp>
#include <bcid/geometry/pn_surface.hpp>
#include <bcid/geometry/point_tree.hpp>
#include <bcid/registration/binding.hpp>
#include <bcid/registration/mesh_features.hpp>
#include <bcid/registration/prepared_target.hpp>

#include <memory>
#include <optional>
#include <vector>

namespace bcid::registration {

/// How the rows are built (see RegistrationOptions for the meaning of each).
struct RowOptions {
    ConstraintMode mode = ConstraintMode::Bilateral;
    geometry::SurfaceKind fe_surface = geometry::SurfaceKind::Pn;
    SharpFeatureOptions sharp;
    double min_normal_cosine = 0.5;       ///< normal compatibility of a binding
    double max_correction = 0.0;          ///< largest gap one row corrects per step (m)
    bool use_fe_features = true;          ///< bind sharp target points feature to feature
    bool fill_uncovered_nodes = true;     ///< FE nodes that no control point covers slide onto the target
    /// Nodes held at their rest positions in all three directions (hold_unmoved) while holding
    /// (set_holding; from the start if hold_from_start); then they take no approach or fill row,
    /// and points bound where every weighted node is held take none either.
    std::vector<Index> held_nodes;
    bool hold_from_start = true;
};

/// Builds the rows of a registration over the FE boundary (faces #F x 3, volume node indices,
/// at rest positions X) and a prepared target. Holds the FE and target surfaces, built once and
/// updated to each state, and the last binding (for the outputs).
class RowBuilder {
public:
    RowBuilder(const MatX3& rest_positions, const MatX3i& boundary_faces, const VecXi& boundary_nodes,
               const PreparedTarget& target, const ControlPoints& points, const RowOptions& options,
               const Logger& logger);
    ~RowBuilder();
    RowBuilder(const RowBuilder&) = delete;
    RowBuilder& operator=(const RowBuilder&) = delete;

    /// The target's control points sliding on the FE surface at positions x (#V x 3, m), rows of
    /// compliance c (m/N); records the binding.
    constraints::ConstraintSet target_to_mesh(const MatX3& x, double compliance);
    /// Every FE surface node sliding onto the target at x, compliance c (the approach).
    constraints::ConstraintSet mesh_to_target(const MatX3& x, double compliance);
    /// The exact phase's rows: target_to_mesh, plus the FE surface nodes that no control point
    /// covers sliding onto the target's curved surface (chosen at the first call).
    constraints::ConstraintSet covered(const MatX3& x, double compliance);
    /// The approach's measure of distance at x: sum over its rows of g^2 / (2 c) (J), for a line
    /// search; no side effect.
    [[nodiscard]] double approach_merit(const MatX3& x, double compliance) const;

    /// The binding of the last target_to_mesh or covered call.
    [[nodiscard]] const Binding& binding() const { return m_binding; }
    /// FE surface nodes that no control point covered (after the first covered call).
    [[nodiscard]] Index uncovered_nodes() const { return m_uncovered ? static_cast<Index>(m_uncovered->size()) : 0; }
    /// The rows that held them at the last covered call.
    [[nodiscard]] Index fill_rows() const { return m_fill_rows; }
    /// The FE surface used by the target's rows (Pn, or Flat for a dense target).
    [[nodiscard]] geometry::SurfaceKind fe_surface() const { return m_options.fe_surface; }
    /// The control points with the directions of their rows (for a point cloud, those found on
    /// the FE surface's sharp features at the first exact binding).
    [[nodiscard]] const ControlPoints& control_points() const { return m_points; }
    /// Points of a cloud given sharp-feature directions from the FE surface.
    [[nodiscard]] Index cloud_sharp_points() const { return m_cloud_sharp; }
    /// The nodes held while holding (RowOptions::held_nodes), in the order of their rows.
    [[nodiscard]] const std::vector<Index>& held_nodes() const { return m_options.held_nodes; }
    /// Holds the held nodes (or lets them slide again) in the sets built from now on.
    void set_holding(bool on) { m_holding = on && !m_options.held_nodes.empty(); }
    [[nodiscard]] bool holding() const { return m_holding; }
    /// The rows of the held nodes in each set (3 per node, after the binding's rows; 0 when not
    /// holding).
    [[nodiscard]] Index held_rows() const { return m_holding ? 3 * static_cast<Index>(m_options.held_nodes.size()) : 0; }
    /// Control points that had rows at the last binding but for the holds.
    [[nodiscard]] Index held_dropped_points() const { return m_held_dropped; }

private:
    Binding bind_nodes(const MatX3& x, double compliance, const std::vector<Index>& nodes, bool curved) const;
    /// Drops the rows of points bound where every weighted node is held.
    void drop_rows_on_held(Binding& b) const;
    /// `set` followed by the held nodes' rows at x, of compliance c.
    constraints::ConstraintSet with_held(constraints::ConstraintSet set, const MatX3& x, double compliance) const;
    void cloud_directions_from_fe(const MatX3& x);
    constraints::ConstraintSet limited(const Binding& b, const char* phase, bool nodes_bound,
                                       const std::vector<Index>* nodes) const;

    const PreparedTarget& m_target;
    ControlPoints m_points;
    RowOptions m_options;
    const Logger& m_logger;
    MatX3i m_boundary_faces;
    MatX3 m_rest;
    std::vector<char> m_held;  ///< per volume node: held (hold_unmoved); empty when none
    std::vector<Index> m_free_surface_nodes;  ///< the surface nodes not held
    bool m_holding = false;
    mutable Index m_held_dropped = 0;
    std::vector<Index> m_surface_nodes;
    Index m_num_dofs = 0;
    geometry::PnSurface m_fe;
    MeshFeatures m_features;
    std::optional<geometry::PnSurface> m_target_flat;
    mutable std::optional<geometry::PnSurface> m_target_curved;
    std::unique_ptr<geometry::PointTree> m_cloud;
    double m_sharp_cosine = 0.0;
    Binding m_binding;
    std::optional<std::vector<Index>> m_uncovered;
    Index m_fill_rows = 0;
    bool m_cloud_directions_done = false;
    Index m_cloud_sharp = 0;
};

}  // namespace bcid::registration
