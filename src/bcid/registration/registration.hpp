// Constraint-based registration of a tet mesh onto a target surface and identification of the
// boundary conditions from the constraint forces at equilibrium (the paper, method.md).
#pragma once

#include <bcid/core/log.hpp>
#include <bcid/fem/corotational_model.hpp>
#include <bcid/geometry/pn_surface.hpp>
#include <bcid/mesh/surface_mesh.hpp>
#include <bcid/mesh/tet_mesh.hpp>
#include <bcid/registration/binding.hpp>
#include <bcid/registration/force_identification.hpp>
#include <bcid/registration/prepared_target.hpp>
#include <bcid/registration/regularised.hpp>
#include <bcid/registration/rigid_alignment.hpp>
#include <bcid/registration/sharp_features.hpp>
#include <bcid/solver/static_solve.hpp>

#include <optional>
#include <string>

namespace bcid::registration {

/// Constraint: Lagrange multipliers, the targets are met exactly (the paper). Penalty: springs
/// of stiffness penalty_stiffness per row (the baseline the paper argues against).
enum class RegistrationMethod { Constraint, Penalty };

/// How the forces are identified once the rows hold. Exact (default, the paper's): the target
/// is met exactly. Regularised: within its noise level, with forces sparse over the surface
/// (registration/regularised.hpp states the problem).
enum class Identification { Exact, Regularised };

/// How the regularised identification's noise level is set. Discrepancy (default): the level
/// given, or estimated from the target, is the tolerance. Plateau: a sweep of tolerances
/// doubling from that level's half to 64 times it, each from the exact registration, and the
/// one at the start of the plateau of the forces (choose_plateau): what sees a model's error,
/// which the target's own estimate does not.
enum class NoiseSelection { Discrepancy, Plateau };

/// Which points the rows hold in the exact phase. TargetToMesh (default, the paper): the target's
/// vertices slide on the FE surface. MeshToTarget: the FE surface nodes slide on the target
/// surface (always feasible, whatever the target's resolution).
enum class BindingDirection { TargetToMesh, MeshToTarget };

/// What to register, in SI units. Nothing about the boundary conditions that made the target
/// is known: only the source mesh, the target (a surface, or points) and the physical
/// parameters.
struct RegistrationProblem {
    mesh::TetMesh source;
    std::string source_name = "source";
    /// The target: a triangle surface (closed or open, repaired as needed), or a point cloud
    /// (no faces).
    mesh::SurfaceMesh target;
    /// (#P x 3) unit outward normals of the target's points, or none (estimated for a cloud).
    MatX3 target_normals;
    std::string target_name = "target";
    fem::Material material;
    /// The target configuration's gravity (m/s^2).
    Vec3 gravity = Vec3::Zero();
    /// The source configuration's gravity (m/s^2): zero for a source at rest. With a loaded
    /// source (a scan), the source is taken as the reference configuration and loaded by the
    /// change of gravity, so the identified forces are the change of the boundary forces between
    /// the two configurations (the paper's section 4.2; README, The change of loads).
    Vec3 gravity_source = Vec3::Zero();
    /// Nodes (indices into source) known to be held: held at their rest positions in all three
    /// directions, as hold_unmoved holds the nodes it finds (which it then does not look for);
    /// the absolute loads pass their held support here. Empty: none.
    std::vector<Index> held_nodes;
    /// (#V x 3, m) where to start instead of the rest positions (the rigid start is then off):
    /// the absolute loads start each pass's registrations where the last pass's ended. Empty: rest.
    MatX3 start_positions;

    /// The gravity that loads the source: gravity - gravity_source.
    [[nodiscard]] Vec3 load_gravity() const { return gravity - gravity_source; }
};

/// Options of the registration (defaults are the paper's method).
struct RegistrationOptions {
    RegistrationMethod method = RegistrationMethod::Constraint;
    Identification identification = Identification::Exact;
    /// The target's noise level sigma (m) for the regularised identification; < 0: estimated
    /// from the target (estimate_noise_level).
    double noise_level = -1.0;
    NoiseSelection noise_selection = NoiseSelection::Discrepancy;
    /// p of the regularised identification's force prior sum_i |f_i|^p, in (0, 1]: 1 the convex
    /// group L1 (default), below 1 sparser (RegularisedOptions::prior_exponent).
    double prior_exponent = 1.0;
    /// Penalty stiffness per row (N/m); <= 0: 10 times the mean diagonal of the rest stiffness.
    double penalty_stiffness = 0.0;
    ConstraintMode constraint = ConstraintMode::Bilateral;
    BindingDirection direction = BindingDirection::TargetToMesh;
    geometry::SurfaceKind surface = geometry::SurfaceKind::Pn;
    SharpFeatureOptions sharp;
    /// Control points: every control_stride-th target vertex (1: all).
    Index control_stride = 1;
    /// Compliance of each constraint row (m/N) for the constraint method; 0: exact.
    double compliance = 0.0;
    /// Rigid alignment of the target onto the source surface first (global search, then ICP).
    bool align = false;
    AlignmentOptions alignment;  ///< its controls and warning threshold
    /// When the alignment leaves several poses of equal fit (a symmetric shape: eight for a
    /// box-like beam), register from each (at most kMostTiedPoses, best fits first) and keep the
    /// one of least potential energy: the pose the identified boundary forces explain with the
    /// least strain and the most work of gravity. Off: the smallest rotation among them.
    bool tied_poses_by_energy = true;
    /// A control point takes part only while the FE normal where it binds is within this angle
    /// (degrees) of the target's normal at the point; >= 180 disables the rejection. At
    /// convergence every point matches its own surface, so this only removes wrong-side
    /// matches on the way (ICP pair rejection).
    double normal_compatibility_deg = 60.0;
    /// A target denser than the FE surface (more control points than FE surface nodes) gives
    /// more rows than the FE surface can meet exactly; then, if set, its rows slide on the flat FE
    /// surface (exactly linear in the nodes: the PN shape's dependence on the vertex normals,
    /// which the rows hold fixed, makes Newton diverge with several points per triangle) and are
    /// met in the least-squares sense (compliance 1 / (1000 mean diag K) unless one is given).
    bool adapt_to_dense_targets = true;
    /// Largest correction of one row's violation per Newton step (m); <= 0: a quarter of the
    /// mean edge length of the source surface. Converged states are not affected.
    double max_correction = 0.0;
    /// FE surface nodes that no control point binds near (none on their incident faces), as a
    /// target coarser than the FE surface leaves them, slide onto the target surface too (a
    /// surface target only: a point cloud's every point is a control point, and the nodes none
    /// binds near are free).
    bool fill_uncovered_nodes = true;
    /// Start from the source moved rigidly onto the target (ICP of the source surface onto the
    /// target's points): the rigid part of a large motion costs no strain, so the rows start
    /// from closer bindings.
    bool rigid_start = true;
    /// The approach's continuation on the body's stiffness (see ApproachOptions): up to this
    /// many decades stiffer, only when the direct approach does not settle; 0 disables it.
    double stiffness_decades = 4.0;
    /// A backtracking line search in the approach (on the energy plus the rows' spring energy).
    bool line_search = false;
    /// Where the organ did not move, it is held: FE surface nodes whose source positions lie
    /// within this distance (m) of the target surface, with at least two such neighbours on the
    /// surface (patches, not the curves where a deformed surface crosses its old place), are held
    /// where they are in all three directions, and the control points on their faces are
    /// dropped (the holds stand for them). The source and the target must share a frame (no
    /// align, no rigid start); a surface target only. 0: off (the paper's sliding rows only).
    /// With the regularised identification the holds join its passes rigidly and outside the
    /// force prior, after exact rows that slide them (or hold them, when sliding fails).
    double hold_unmoved = 0.0;
    /// k of the normal estimation of a point cloud without normals: 8 stays on one face of a
    /// narrow part (the paper's beam has 6 points across a face; 12 mixes in the faces beside and
    /// tilts the normals by 12 degrees in the median, 8 by 0.6).
    Index normal_neighbours = 8;
    solver::StaticOptions solver;
    RegionOptions regions;
};

/// Most tied alignment poses registered to choose among them (tied_poses_by_energy).
inline constexpr Index kMostTiedPoses = 8;

/// Potential energies (J) within this fraction of each other tie: the poses are copies of one
/// another under a symmetry of the shape and of the loads, and the smallest rotation is kept.
inline constexpr double kTiedEnergyFraction = 1e-6;

/// The registration from one of the alignment's tied poses.
struct TiedPoseRegistration {
    double angle_deg = 0.0;         ///< rotation of the pose (degrees)
    double rms = 0.0;               ///< its RMS distance to the source after the rigid fit (m)
    bool converged = false;         ///< its registration converged
    double potential_energy = 0.0;  ///< of its registered state (J)
};

/// Outcome of a registration.
struct RegistrationResult {
    solver::StaticResult solve;
    std::optional<AlignmentResult> alignment;
    /// One per tied pose registered (tied_poses_by_energy), the alignment's candidates' order;
    /// empty when the alignment had one pose.
    std::vector<TiedPoseRegistration> tied_poses;
    Index chosen_pose = 0;              ///< the one kept, in tied_poses
    ControlPoints control_points;       ///< the target points used (aligned when align is set)
    Binding binding;                    ///< the final binding at equilibrium
    Index inverted_elements = 0;        ///< tets with det F <= 0 in the registered mesh
    bool kept_from_inverting = false;   ///< the attempt kept its Newton steps from inverting elements
    VecX point_lambda;                  ///< (#C) sum of the point's multipliers (N); > 0 pushes in
    MatX3 point_force;                  ///< (#C x 3) force of the point on the body (N)
    /// (#C x 3) the direction of the point's first row in the solve (its force is -lambda along
    /// it for a point with one row); where it had none, the normal at its final binding.
    MatX3 point_normal;
    /// The binding rows of the solve's constraint set (its first multipliers, in order): which
    /// control point each belongs to and its direction; point_lambda and point_force sum them.
    /// `binding` is the re-binding at the result, which may give the points other rows.
    std::vector<BindingRow> point_rows;
    /// (#C) final |q_i - q_s| (m): the distance of q_i to the registered surface at the point it
    /// is bound to (on a PN patch, or on an FE crease for a point on a sharp feature).
    VecX point_distance;
    double mean_distance = 0.0, max_distance = 0.0;  ///< of point_distance (m)
    MatX3 displacement;                 ///< (#V x 3) m
    fem::VonMisesField von_mises;       ///< Pa
    MatX3i boundary_faces;              ///< (#F x 3) volume node indices
    SurfaceForces forces;               ///< nodal forces, areas, densities on the surface
    std::vector<BoundaryRegion> regions;
    Vec3 resultant = Vec3::Zero();      ///< sum of all identified forces (N)
    double weight = 0.0;                ///< |sum m_i g| (N)
    double strain_energy = 0.0;         ///< of the registered state (J)
    double potential_energy = 0.0;      ///< strain energy - work of gravity, f . u (J)
    double penalty_stiffness = 0.0;     ///< the stiffness used by the penalty method (N/m)
    Index sharp_points = 0;             ///< control points on sharp features
    Index approach_iterations = 0;      ///< Newton iterations of the soft approach phase
    Index approach_stages = 0;          ///< its accepted continuation stages (1: direct)
    double approach_stiffness_factor = 1.0;  ///< how much stiffer the body was at its first stage
    bool approach_settled = false;      ///< the approach converged or ended by cycling
    Index approach_budget = 0;          ///< the Newton budget of the attempt's approach (per stage)
    /// The exact rows converged only with the load ramped (a last attempt's, attempt_plan.hpp)
    bool exact_load_ramped = false;
    /// The exact rows converged only with damped Newton steps (ExactRowsOptions::damped_step_fraction)
    bool exact_damped = false;
    std::optional<RigidTransform> rigid_start;  ///< the rigid start of the attempt that counts, if any
    /// hold_unmoved: started from the registration without the holds, which did not converge
    /// from rest with them
    bool from_unheld = false;
    /// started from RegistrationProblem::start_positions (the rigid start is then off)
    bool given_start = false;
    /// the regularised identification with holds: its exact rows held the held nodes too, since
    /// sliding them (as they do first) did not converge
    bool exact_rows_held = false;
    Index attempts = 0;                 ///< attempts begun (attempt_plan.hpp); 1: the first one converged
    Index target_points = 0;            ///< points of the prepared target
    Index rim_points = 0;               ///< of them on the rim of the data (open edges, cloud rim)
    bool point_cloud = false;           ///< the target had no faces
    std::vector<std::string> warnings;  ///< what was repaired, estimated or is doubtful
    bool dense_target = false;          ///< the target was denser than the FE surface (see options)
    /// FE surface nodes that no control point bound near at the final binding, and the rows
    /// that held them on the target (fill_uncovered_nodes)
    Index uncovered_nodes = 0;
    Index uncovered_node_rows = 0;
    /// hold_unmoved: the held nodes (volume indices) and the control points dropped on their faces
    std::vector<Index> held_nodes;
    Index held_dropped_points = 0;
    double compliance = 0.0;            ///< the rows' compliance used (m/N)
    /// The regularised identification's report, when it ran.
    std::optional<RegularisedReport> regularised;
    /// noise_selection plateau: the sweep, in order of the levels, and the one kept (an index;
    /// -1: no knee, the level it started from was kept).
    std::vector<NoiseSweepPoint> noise_sweep;
    Index noise_sweep_chosen = -1;
    geometry::SurfaceKind surface = geometry::SurfaceKind::Pn;  ///< the FE surface used
    double wall_time_s = 0.0;
};

/// Registers problem.source onto problem.target (see prepare_target for what is done to the
/// target). Throws bcid::Error for invalid input: too few target points, a NaN, an invalid mesh
/// or material, a target in other length units or one that does not overlap the source (unless
/// align is set). Non-convergence is reported in result.solve.
RegistrationResult register_mesh(const RegistrationProblem& problem,
                                 const RegistrationOptions& options, const Logger& logger = {});

}  // namespace bcid::registration
