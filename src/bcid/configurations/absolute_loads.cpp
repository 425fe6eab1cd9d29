// Absolute loads and the rest shape from several loaded configurations (absolute_loads.hpp).
#include <bcid/configurations/absolute_loads.hpp>

#include <bcid/core/error.hpp>
#include <bcid/fem/corotational_model.hpp>
#include <bcid/geometry/pn_surface.hpp>
#include <bcid/linalg/polar_decomposition.hpp>
#include <bcid/geometry/vertex_normals.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/metrics/force_recovery.hpp>
#include <bcid/simulation/direct_simulation.hpp>

#include <bcid/registration/rigid_transform.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

namespace bcid::configurations {

std::array<Index, 3> far_apart_nodes(const MatX3& x) {
    const Vec3 c = x.colwise().mean().transpose();
    Index a = 0, b = 0, d = 0;
    (x.rowwise() - c.transpose()).rowwise().squaredNorm().maxCoeff(&a);
    (x.rowwise() - x.row(a)).rowwise().squaredNorm().maxCoeff(&b);
    const Vec3 axis = (x.row(b) - x.row(a)).transpose().normalized();
    VecX off(x.rows());
    for (Index i = 0; i < x.rows(); ++i) {
        const Vec3 v = (x.row(i) - x.row(a)).transpose();
        off[i] = (v - v.dot(axis) * axis).squaredNorm();
    }
    off.maxCoeff(&d);
    return {a, b, d};
}

MatX3 sparsest_absolute_forces(const std::vector<MatX3>& changes, const std::vector<Index>& nodes, const MatX3& x,
                               const VecX& masses, const Vec3& gravity, int iterations, int* passes) {
    const Index n = x.rows();
    const Index k = static_cast<Index>(nodes.size());
    if (k < 3) fail("absolute loads: {} surface nodes carry forces, three are needed", k);
    // Balance about the centroid c: A F = b with rows (sum F) and (sum (x - c) x F).
    const Vec3 c = x.colwise().mean().transpose();
    Vec3 weight_force = Vec3::Zero(), weight_moment = Vec3::Zero();
    for (Index v = 0; v < n; ++v) {
        weight_force += masses[v] * gravity;
        weight_moment += (x.row(v).transpose() - c).cross(masses[v] * gravity);
    }
    Eigen::Matrix<double, 6, 1> b;
    b << -weight_force, -weight_moment;
    std::vector<Eigen::Matrix<double, 6, 3>> a(static_cast<size_t>(k));
    for (Index j = 0; j < k; ++j) {
        a[static_cast<size_t>(j)].topRows<3>() = Mat3::Identity();
        a[static_cast<size_t>(j)].bottomRows<3>() = linalg::cross_matrix(x.row(nodes[static_cast<size_t>(j)]).transpose() - c);
    }
    double scale = 0.0;
    for (const MatX3& d : changes)
        for (const Index v : nodes) scale = std::max(scale, d.row(v).norm());
    scale = std::max(scale, weight_force.norm() / static_cast<double>(k));
    const double floor = 1e-9 * scale;
    // Weighted least squares: minimise sum_i sum_v w_iv |F_v + d_iv|^2 subject to A F = b; per node
    // the free minimiser F0_v = -(sum_i w_iv d_iv) / W_v with W_v = sum_i w_iv, then
    // F = F0 + W^-1 A^T mu with (A W^-1 A^T) mu = b - A F0. Weights w_iv = 1 / max(|F_v + d_iv|, floor).
    MatX3 f = MatX3::Zero(k, 3);
    std::vector<VecX> w(changes.size(), VecX::Ones(k));
    int pass = 0;
    for (; pass < iterations; ++pass) {
        MatX3 f0(k, 3);
        VecX total(k);
        for (Index j = 0; j < k; ++j) {
            Vec3 s = Vec3::Zero();
            double wsum = 0.0;
            for (size_t i = 0; i < changes.size(); ++i) {
                s += w[i][j] * changes[i].row(nodes[static_cast<size_t>(j)]).transpose();
                wsum += w[i][j];
            }
            f0.row(j) = (-s / wsum).transpose();
            total[j] = wsum;
        }
        Eigen::Matrix<double, 6, 6> m = Eigen::Matrix<double, 6, 6>::Zero();
        Eigen::Matrix<double, 6, 1> r = b;
        for (Index j = 0; j < k; ++j) {
            const auto& aj = a[static_cast<size_t>(j)];
            m += aj * aj.transpose() / total[j];
            r -= aj * f0.row(j).transpose();
        }
        const Eigen::Matrix<double, 6, 1> mu = m.ldlt().solve(r);
        MatX3 next(k, 3);
        for (Index j = 0; j < k; ++j)
            next.row(j) = f0.row(j) + (a[static_cast<size_t>(j)].transpose() * mu).transpose() / total[j];
        const double change = (next - f).cwiseAbs().maxCoeff();
        f = next;
        for (size_t i = 0; i < changes.size(); ++i)
            for (Index j = 0; j < k; ++j)
                w[i][j] = 1.0 / std::max((f.row(j) + changes[i].row(nodes[static_cast<size_t>(j)])).norm(), floor);
        if (pass > 0 && change <= 1e-10 * scale) {
            ++pass;
            break;
        }
    }
    if (passes != nullptr) *passes = pass;
    MatX3 out = MatX3::Zero(n, 3);
    for (Index j = 0; j < k; ++j) out.row(nodes[static_cast<size_t>(j)]) = f.row(j);
    return out;
}

MatX3 smallest_compressive_forces(const std::vector<MatX3>& changes, const std::vector<Index>& nodes,
                                  const MatX3& normals, double zero_fraction) {
    MatX3 out = MatX3::Zero(normals.rows(), 3);
    for (const Index v : nodes) {
        const Vec3 n = normals.row(v).transpose();
        double largest = 0.0;
        for (const MatX3& d : changes) largest = std::max(largest, d.row(v).norm());
        if (!(largest > 0.0)) continue;
        // Candidates: no force in the source configuration, or the force that leaves configuration
        // i without one (-dF_i). The best leaves the most configurations without a force (within
        // zero_fraction of the largest change), then every configuration pushing on the surface
        // (F_i . n <= 0: contacts do not pull), then is none, then has the least total force.
        struct Score {
            int zeros = 0;
            bool pushes = true, none = false;
            double total = 0.0;
        };
        const auto better = [](const Score& a, const Score& b) {
            if (a.zeros != b.zeros) return a.zeros > b.zeros;
            if (a.pushes != b.pushes) return a.pushes;
            if (a.none != b.none) return a.none;
            return a.total < b.total;
        };
        Score best;
        best.zeros = -1;
        Vec3 chosen = Vec3::Zero();
        for (size_t c = 0; c <= changes.size(); ++c) {
            const Vec3 candidate = c == 0 ? Vec3::Zero() : Vec3(-changes[c - 1].row(v).transpose());
            Score score;
            score.none = c == 0;
            for (const MatX3& d : changes) {
                const Vec3 f = candidate + d.row(v).transpose();
                score.total += f.norm();
                if (f.norm() <= zero_fraction * largest) ++score.zeros;
                if (f.dot(n) > 1e-3 * f.norm()) score.pushes = false;
            }
            if (better(score, best)) {
                best = score;
                chosen = candidate;
            }
        }
        out.row(v) = chosen.transpose();
    }
    return out;
}

MatX3 forward_from_rest(const mesh::TetMesh& mesh, const MatX3& rest, const fem::Material& material, const Vec3& gravity,
                        const MatX3& forces, const MatX3& deformed, const std::vector<Index>& held_nodes) {
    simulation::SimulationScene scene;
    scene.mesh = mesh;
    scene.mesh.rest_positions = rest;
    scene.mesh_source = "the rest shape's forward solve";
    scene.material = material;
    scene.gravity = gravity;
    const std::array<Index, 3> spread = far_apart_nodes(deformed);
    const std::vector<Index> held = held_nodes.empty() ? std::vector<Index>(spread.begin(), spread.end()) : held_nodes;
    scene.fixed.push_back(simulation::NodeIdSelector{held});
    MatX3 to(static_cast<Index>(held.size()), 3);
    for (size_t k = 0; k < held.size(); ++k) to.row(static_cast<Index>(k)) = deformed.row(held[k]);
    scene.fixed_positions = {to};
    scene.nodal_forces = forces;
    scene.start_positions = deformed;
    scene.solver.relative_tolerance = 1e-10;
    const simulation::SimulationResult r = simulation::run_simulation(scene);
    if (!r.solve.converged) fail("the forward solve from the rest shape did not converge: {}", r.solve.message);
    return r.solve.positions;
}

RestShapeFixedPoint find_rest_shape(const MatX3& target, const MatX3& start,
                                    const std::function<MatX3(const MatX3&)>& forward, double tolerance,
                                    int max_iterations, const Logger& logger, int pass) {
    if (start.rows() != target.rows())
        fail("the rest shape's fixed point starts from {} nodes for a target of {}", start.rows(), target.rows());
    RestShapeFixedPoint out;
    out.rest = start;
    out.residual = std::numeric_limits<double>::infinity();
    double omega = 1.0;
    MatX3 last_rest = start, last_step;
    for (out.iterations = 0; out.iterations < max_iterations; ++out.iterations) {
        MatX3 y;
        std::string error;
        try {
            y = forward(out.rest);
        } catch (const Error& e) {
            error = e.what();
        }
        if (error.empty() && y.rows() != target.rows())
            fail("the forward solve gave {} positions for the {} nodes of the rest shape", y.rows(), target.rows());
        const double residual =
            error.empty() ? (y - target).rowwise().norm().maxCoeff() : std::numeric_limits<double>::infinity();
        logger.info("pass {}, rest shape {:3d}: the forward solve is {:.3e} m from the source{}", pass, out.iterations,
                    residual, error.empty() ? "" : " (it failed)");
        if (last_step.rows() == 0 && !error.empty()) {  // the start itself: no step to halve
            out.failure = error;
            ++out.iterations;
            break;
        }
        if (last_step.rows() > 0 && !(residual < out.residual)) {
            omega *= 0.5;
            if (omega < 1e-3) break;
            out.rest = last_rest + omega * last_step;
            continue;
        }
        out.residual = residual;
        if (residual <= tolerance) {
            out.converged = true;
            break;
        }
        last_rest = out.rest;
        last_step = target - y;
        omega = std::min(1.0, 2.0 * omega);
        out.rest += omega * last_step;
    }
    if (!out.converged) out.rest = last_rest;
    return out;
}

AbsoluteResult estimate_absolute_loads(std::vector<registration::RegistrationProblem> problems, size_t source_index,
                                       const registration::RegistrationOptions& options,
                                       const AbsoluteOptions& absolute, const Logger& logger) {
    if (options.align)
        fail("absolute loads: the targets must be in the source's frame (the held support does not move between "
             "them): align the scans first and register without align");
    if (problems.size() < 2)
        fail("absolute loads need at least two configurations (got {}): one configuration gives only the change of "
             "loads",
             problems.size());
    if (source_index >= problems.size()) fail("the source configuration {} is not one of the {}", source_index, problems.size());
    const mesh::TetMesh& source = problems[source_index].source;
    for (const auto& p : problems)
        if (p.source.num_nodes() != source.num_nodes() || p.source.num_tets() != source.num_tets() ||
            p.source.tets != source.tets || p.source.rest_positions != source.rest_positions)
            fail("absolute loads: every configuration must start from the same source mesh");
    const Vec3 g_s = problems[source_index].gravity;
    AbsoluteResult out;

    // 1. The change of loads onto every configuration.
    std::vector<MatX3> changes;
    for (size_t i = 0; i < problems.size(); ++i) {
        registration::RegistrationProblem p = problems[i];
        p.gravity_source = g_s;
        logger.info("configuration {} of {}: change of loads from the source ({})", i + 1, problems.size(), p.target_name);
        out.changes.push_back(registration::register_mesh(p, options, logger));
        const auto& r = out.changes.back();
        if (!r.solve.converged) fail("configuration {} ({}): the change-of-loads registration did not converge: {}", i + 1,
                                     p.target_name, r.solve.message);
        changes.push_back(r.solve.constraint_forces);
    }

    const fem::CorotationalModel model(source, problems[source_index].material, problems[source_index].source_name);
    const mesh::BoundarySurface boundary = mesh::extract_boundary(source.tets, source.num_nodes());
    const std::vector<Index> surface(boundary.nodes.data(), boundary.nodes.data() + boundary.nodes.size());
    const MatX3& xs = source.rest_positions;
    const double size = bounding_box_diagonal(xs);
    // The held support: surface nodes that stay where they are in every configuration.
    double largest_move = 0.0;
    for (const auto& r : out.changes) largest_move = std::max(largest_move, r.displacement.rowwise().norm().maxCoeff());
    // Off a surface target, how far each node is from it (a node of a held patch lies on every
    // target); a point cloud target tells only by the registration's displacement.
    VecX off = VecX::Zero(xs.rows());
    for (size_t i = 0; i < problems.size(); ++i) {
        const auto& target = problems[i].target;
        if (target.faces.rows() == 0) {
            off = off.cwiseMax(out.changes[i].displacement.rowwise().norm());
            continue;
        }
        geometry::PnSurfaceOptions flat;
        flat.kind = geometry::SurfaceKind::Flat;
        const geometry::PnSurface surface_i(target.positions, target.faces, flat);
        MatX3 queries(static_cast<Index>(surface.size()), 3);
        for (size_t k = 0; k < surface.size(); ++k) queries.row(static_cast<Index>(k)) = xs.row(surface[k]);
        const std::vector<geometry::ClosestPoint> closest = surface_i.closest_points(queries);
        for (size_t k = 0; k < surface.size(); ++k)
            off[surface[k]] = std::max(off[surface[k]], std::abs(closest[k].signed_distance));
    }
    for (const Index v : surface)
        if (off[v] <= absolute.held_fraction * largest_move) out.held.push_back(v);
    if (out.held.size() < 3) out.held.clear();
    // The forward model holds the held nodes; the others are free, with a contact force where
    // the changes show one (smallest_compressive_forces).
    std::vector<Index> free_surface;
    std::set_difference(surface.begin(), surface.end(), out.held.begin(), out.held.end(), std::back_inserter(free_surface));
    const std::vector<Index>& forward_held = out.held;
    const MatX3 normals = geometry::vertex_normals(xs, boundary.faces);
    logger.info("{} of {} surface nodes stay within {:.1e} m in every configuration{}", out.held.size(), surface.size(),
                absolute.held_fraction * largest_move,
                out.held.empty() ? ": no held support, the forces are the sparsest balanced ones"
                                 : ": held, the others free but for contact forces");
    MatX3 rest = xs;
    for (out.outer_iterations = 1;; ++out.outer_iterations) {
        // 2. The source configuration's absolute forces off the held support: each node's smallest
        // compressive normal force that leaves every configuration's compressive; without a held
        // support, the sparsest balanced forces.
        out.source_forces = out.held.empty()
                                ? sparsest_absolute_forces(changes, surface, xs, model.lumped_masses(), g_s,
                                                           absolute.irls_iterations, &out.irls_passes)
                                : smallest_compressive_forces(changes, free_surface, normals, absolute.zero_fraction);
        // 3. The rest shape: R <- R + (x_s - y(R)), y(R) the forward solve from R under g_s and F_s,
        // the held support where it is in the source.
        const auto forward = [&](const MatX3& r) {
            return forward_from_rest(source, r, problems[source_index].material, g_s, out.source_forces, xs,
                                     forward_held);
        };
        RestShapeFixedPoint fixed =
            find_rest_shape(xs, rest, forward, absolute.rest_tolerance * size, absolute.max_rest_iterations, logger,
                            out.outer_iterations);
        rest = std::move(fixed.rest);
        out.rest_iterations = fixed.iterations;
        out.rest_residual = fixed.residual;
        out.rest_converged = fixed.converged;
        if (!out.rest_converged) {
            out.message =
                !fixed.failure.empty()
                    ? fmt::format("the forward solve from the source as the rest shape failed (the source's forces "
                                  "as the change of loads chose them cannot be held by the held support): {}",
                                  fixed.failure)
                    : fmt::format("the rest shape's fixed point did not reach {:.1e} of the size in {} iterations "
                                  "(the forward solve from the best rest shape ends {:.3e} m from the source; are "
                                  "the deformations too large for the supports to be told from the change of loads?)",
                                  absolute.rest_tolerance, out.rest_iterations, out.rest_residual);
            // The first pass's best try; in a later one the last pass's rest shape stays, with
            // the registrations made from it.
            if (out.absolute.empty()) out.rest = rest;
            break;
        }
        if (out.held.empty()) {
            std::vector<Index> supports;
            const double largest = out.source_forces.rowwise().norm().maxCoeff();
            for (Index v = 0; v < xs.rows(); ++v)
                if (out.source_forces.row(v).norm() >= absolute.support_fraction * largest) supports.push_back(v);
            if (supports.size() >= 3) rest = registration::best_fit(rest, xs, supports).apply(rest);
        }
        const double moved = out.rest.rows() == rest.rows() ? (rest - out.rest).rowwise().norm().maxCoeff()
                                                             : (rest - xs).rowwise().norm().maxCoeff();
        out.rest = rest;

        // 4. Each configuration from the rest shape under its own gravity.
        std::vector<registration::RegistrationResult> previous = std::move(out.absolute);
        out.absolute.clear();
        for (size_t i = 0; i < problems.size(); ++i) {
            registration::RegistrationProblem p = problems[i];
            p.source.rest_positions = out.rest;
            if (i < previous.size() && previous[i].solve.converged) p.start_positions = previous[i].solve.positions;
            p.gravity_source = Vec3::Zero();
            if (absolute.hold_support) p.held_nodes = out.held;
            logger.info("pass {}, configuration {} of {}: absolute loads from the rest shape ({})", out.outer_iterations,
                        i + 1, problems.size(), p.target_name);
            out.absolute.push_back(registration::register_mesh(p, options, logger));
            if (!out.absolute.back().solve.converged) {
                out.message = fmt::format("configuration {} ({}): the registration from the rest shape did not converge: {}",
                                          i + 1, p.target_name, out.absolute.back().solve.message);
                out.rest_converged = false;
                return out;
            }
        }
        // The rest shape moved by `moved` in this pass: done when that is small against how far
        // it is from the source, else the changes between the configurations, now measured from
        // the rest shape instead of the loaded source, make the next pass.
        out.rest_change = moved;
        const double scale = (out.rest - xs).rowwise().norm().maxCoeff();
        logger.info("pass {}: the rest shape moved {:.3e} m ({:.2e} of its distance to the source)", out.outer_iterations,
                    moved, scale > 0.0 ? moved / scale : 0.0);
        if (moved <= absolute.pass_tolerance * scale || out.outer_iterations >= absolute.max_passes) break;
        const MatX3& fs = out.absolute[source_index].solve.constraint_forces;
        for (size_t i = 0; i < problems.size(); ++i) changes[i] = out.absolute[i].solve.constraint_forces - fs;
    }
    return out;
}

}  // namespace bcid::configurations
