// Several configurations of one organ: its rest shape and each configuration's absolute boundary
// forces, from N >= 2 loaded configurations (the surfaces and gravity vectors) and the material
// (README, Several configurations, states the equations).
#pragma once

#include <bcid/core/log.hpp>
#include <bcid/registration/registration.hpp>

#include <array>
#include <functional>
#include <string>
#include <vector>

namespace bcid::configurations {

struct AbsoluteOptions {
    /// Fixed-point iterations on the rest shape (each one forward solve) before giving up.
    int max_rest_iterations = 60;
    /// The rest shape is found when the forward solve from it reproduces the source
    /// configuration within this fraction of the source's bounding-box diagonal.
    double rest_tolerance = 1e-7;
    /// Iteratively reweighted least-squares passes of the sparse absolute forces.
    int irls_iterations = 60;
    /// A node's force counts as a support (for placing the rest shape) above this fraction of
    /// the largest nodal force.
    double support_fraction = 0.05;
    /// A surface node is held (a support fixed in the body, as a ligament) when it moves by at
    /// most this fraction of the largest displacement between the configurations, in all of them.
    double held_fraction = 1e-3;
    /// A configuration's force counts as none below this fraction of the node's largest change
    /// (see smallest_compressive_forces).
    double zero_fraction = 0.2;
    /// Passes of steps 2 to 4 (each pass measures the changes between the configurations from
    /// the last rest shape) at most, ...
    int max_passes = 8;
    /// ... ended when a pass moves the rest shape by less than this fraction of its distance to
    /// the source.
    double pass_tolerance = 0.01;
    /// The registrations from the rest shape (step 4) hold the held support where the rest shape
    /// has it, in all three directions (RegistrationProblem::held_nodes), as the model of the
    /// absolute loads and `bcid predict` do; the sliding rows alone cannot carry its shear.
    bool hold_support = true;
};

struct AbsoluteResult {
    /// 1. The change of loads: the source registered onto each configuration with gravity_source
    /// its own configuration's gravity (one per configuration, the source's own included).
    std::vector<registration::RegistrationResult> changes;
    /// The held support (sorted surface nodes; empty: none found): nodes that lie on every
    /// configuration's surface.
    std::vector<Index> held;
    /// 2. The source configuration's absolute nodal forces (N, #V x 3): the sparsest over all
    /// configurations, F_s = argmin sum_i sum_v |F_v + dF_i,v| subject to force and moment balance.
    MatX3 source_forces;
    int irls_passes = 0;
    /// 3. The rest shape (m, #V x 3): the forward solve from it, under the source configuration's
    /// gravity and F_s, reproduces the source; placed rigidly so that its supports (nodes whose
    /// |F_s| >= support_fraction max) lie where they are in the source.
    /// When a pass after the first does not find it, the last pass's (the one `absolute` was
    /// registered from) stays; when the first does not, its best try.
    MatX3 rest;
    int rest_iterations = 0;
    double rest_residual = 0.0;  ///< m, max node distance of the last forward solve to the source
    bool rest_converged = false;
    std::string message;         ///< why the rest shape was not found
    int outer_iterations = 0;    ///< passes of steps 2 to 4
    double rest_change = 0.0;    ///< m, how far the last pass moved the rest shape
    /// 4. Each configuration registered from the rest shape with its own gravity (absolute):
    /// its forces are that configuration's absolute boundary forces.
    std::vector<registration::RegistrationResult> absolute;
};

/// `problems[i]`: the same source mesh (the organ in configuration `source_index`, loaded),
/// configuration i's target and gravity, the material; gravity_source is set here. Throws
/// bcid::Error for fewer than two configurations or a source that differs between them.
AbsoluteResult estimate_absolute_loads(std::vector<registration::RegistrationProblem> problems, size_t source_index,
                                       const registration::RegistrationOptions& options,
                                       const AbsoluteOptions& absolute = {}, const Logger& logger = {});

/// The forward solve of step 3: `rest` (#V x 3) under `gravity` and dead nodal `forces`, the
/// `held_nodes` (or, if none, three far-apart nodes) held where `deformed` has them, Newton
/// started at `deformed`. Returns the equilibrium positions; throws bcid::Error if it does not
/// converge.
MatX3 forward_from_rest(const mesh::TetMesh& mesh, const MatX3& rest, const fem::Material& material, const Vec3& gravity,
                        const MatX3& forces, const MatX3& deformed, const std::vector<Index>& held_nodes = {});

/// The rest shape's fixed point of step 3, as found.
struct RestShapeFixedPoint {
    MatX3 rest;                ///< the best rest shape (the start when no forward solve succeeded)
    int iterations = 0;        ///< forward solves tried
    double residual = 0.0;     ///< m, max node distance of the best forward solve to `target`
    bool converged = false;
    std::string failure;       ///< the first forward solve's error when it had none to go from
};

/// R <- R + w (target - forward(R)) from `start`, w doubled after a step that brings forward(R)
/// closer to `target` (at most 1) and halved, from the last good R, after one that does not or
/// whose forward solve throws bcid::Error; until max_v |forward_v(R) - target_v| <= `tolerance`
/// (converged), `max_iterations` forward solves, or w below 1e-3. When the first forward solve
/// throws there is no step to halve: it stops there with its message in `failure`. Throws
/// bcid::Error itself for a start of another node count than `target`, or a forward map that
/// returns another.
RestShapeFixedPoint find_rest_shape(const MatX3& target, const MatX3& start,
                                    const std::function<MatX3(const MatX3&)>& forward, double tolerance,
                                    int max_iterations, const Logger& logger = {}, int pass = 1);

/// Three nodes of `x` (#V x 3) far apart and not on one line: the farthest from the centroid, the
/// farthest from it, and the farthest from the line through both (they hold a body's rigid modes).
std::array<Index, 3> far_apart_nodes(const MatX3& x);

/// Per node of `nodes`: the source configuration's force F (changes[i] = F_i - F, one per
/// configuration, the source's own zero) chosen among 0 and each -changes[i] (the sparsest
/// choices: some configuration then carries no force there). The choice leaves the most
/// configurations without a force (|F_i| <= zero_fraction max_i |changes[i]|), then every
/// configuration pushing on the surface (F_i . n <= 0, n the outward normal of `normals`:
/// contacts do not pull), then is no force, then has the least sum_i |F_i|. Zero elsewhere.
MatX3 smallest_compressive_forces(const std::vector<MatX3>& changes, const std::vector<Index>& nodes,
                                  const MatX3& normals, double zero_fraction = 0.2);

/// Without a held support: F minimising sum_i sum_v |F_v + changes[i]_v| (Euclidean norm per node)
/// over the nodes of `nodes`, subject to sum_v F_v = -sum_v m_v g and
/// sum_v (x_v - c) x F_v = -sum_v m_v (x_v - c) x g at positions x (c their centroid), by
/// iteratively reweighted least squares; zero off `nodes`.
MatX3 sparsest_absolute_forces(const std::vector<MatX3>& changes, const std::vector<Index>& nodes, const MatX3& x,
                               const VecX& masses, const Vec3& gravity, int iterations, int* passes = nullptr);

}  // namespace bcid::configurations
