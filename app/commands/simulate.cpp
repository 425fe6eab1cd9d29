// bcid simulate: the direct simulation of a scene to static equilibrium, with its outputs.
#include "commands/commands.hpp"
#include "commands/common.hpp"
#include "commands/output_folder.hpp"
#include "commands/outputs.hpp"
#include "config/parse_scene.hpp"

#include <bcid/config.hpp>
#include <bcid/core/error.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/mesh/io/write_mesh.hpp>
#include <bcid/mesh/io/write_surface.hpp>
#include <bcid/mesh/tet_mesh.hpp>
#include <bcid/simulation/direct_simulation.hpp>

#include <Eigen/Geometry>

#include <chrono>

namespace bcid::app {

namespace {

nlohmann::json summary_json(const ParsedScene& parsed, const simulation::SimulationResult& r,
                            double wall_time_s) {
    const auto& s = r.solve;
    nlohmann::json j;
    j["bcid_version"] = config::kVersion;
    j["run"] = run_json();
    j["scene"] = parsed.scene_path.string();
    j["mesh"] = parsed.mesh_path.string();
    j["nodes"] = parsed.scene.mesh.num_nodes();
    j["elements"] = parsed.scene.mesh.num_tets();
    j["material"] = material_json(parsed.scene.material);
    j["converged"] = s.converged;
    if (!s.converged) j["message"] = s.message;
    j["iterations"] = r.total_iterations;
    j["steps_stopped_at_obstacles"] = r.steps_stopped_at_obstacles;
    j["last_step_iterations"] = s.iterations;
    nlohmann::json steps = nlohmann::json::array();
    for (const auto& a : r.load_steps)
        steps.push_back({{"load_factor", a.load_factor}, {"iterations", a.iterations}, {"converged", a.converged}});
    j["load_steps"] = steps;
    j["load_factor"] = r.load_factor;
    j["final_residual_N"] = s.residual;
    j["load_N"] = s.load;
    j["relative_residual"] = s.load > 0 ? s.residual / s.load : 0.0;
    j["max_constraint_violation_m"] = s.violation;
    j["fixed_nodes"] = r.fixed_nodes.size();
    j["contacts"] = r.contacts;
    j["sticking_contacts"] = r.sticking_contacts;
    j["slipping_contacts"] = r.slipping_contacts;
    j["max_penetration_m"] = r.max_penetration;
    j["constraint_solver"] = {{"iterations", s.constraint_report.iterations},
                              {"final_violation_m", s.constraint_report.violation},
                              {"converged", s.constraint_report.converged}};
    nlohmann::json bodies = nlohmann::json::array();
    for (const auto& b : r.bodies) {
        const Eigen::Quaterniond q(b.rotation);
        bodies.push_back({{"name", b.name},
                          {"center_m", vec_json(b.center)},
                          {"rotation_quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}},
                          {"velocity_m_per_s", vec_json(b.velocity)},
                          {"last_step_m", vec_json(b.last_step)},
                          {"contact_force_N", vec_json(b.contact_force)},
                          {"weight_N", b.weight}});
    }
    j["rigid_bodies"] = bodies;
    nlohmann::json obstacles = nlohmann::json::array();
    for (size_t o = 0; o < r.obstacles.size(); ++o) {
        const auto& ob = r.obstacles[o];
        nlohmann::json e{{"kind", simulation::obstacle_kind(ob)},
                         {"reference_point_m", vec_json(simulation::reference_point(ob))},
                         {"contact_force_N", vec_json(r.obstacle_forces[o])}};
        if (const auto* plane = std::get_if<simulation::PlaneObstacle>(&ob)) e["normal"] = vec_json(plane->normal);
        obstacles.push_back(e);
    }
    j["obstacles"] = obstacles;
    j["total_rigid_body_weight_N"] = r.total_body_weight;
    j["total_weight_N"] = r.total_weight;
    const auto& scene = parsed.scene;
    if (scene.nodal_forces.rows() != 0) {
        const Vec3 f = sum_of_rows(scene.nodal_forces);
        j["nodal_force_resultant_N"] = {f.x(), f.y(), f.z()};
    }
    j["start"] = scene.start_positions.rows() != 0 ? "given" : "rest";
    j["total_constraint_force_N"] = vec_json(r.total_constraint_force);
    j["max_displacement_m"] = r.displacement.rowwise().norm().maxCoeff();
    j["max_von_mises_Pa"] = r.von_mises.nodal.maxCoeff();
    j["inverted_elements"] = r.inverted_elements;
    j["warnings"] = r.warnings;
    j["strain_energy_J"] = r.strain_energy;
    j["potential_energy_J"] = r.potential_energy;
    j["threads"] = thread_count();
    j["wall_time_s"] = wall_time_s;
    nlohmann::json history = nlohmann::json::array();
    for (const auto& h : s.history)
        history.push_back({{"iteration", h.iteration}, {"residual_N", h.residual},
                           {"violation_m", h.violation}, {"step_m", h.step},
                           {"rkr_fallback", h.fell_back_to_rkr}, {"step_fraction", h.step_fraction}});
    j["history"] = history;
    return j;
}

mesh::io::MeshArrays result_arrays(const simulation::SimulationResult& r) {
    mesh::io::MeshArrays a;
    a.point_arrays.push_back({"displacement", MatX(r.displacement), false});
    a.point_arrays.push_back({"von_mises", MatX(r.von_mises.nodal), false});
    a.point_arrays.push_back({"constraint_force", MatX(r.constraint_force), false});
    a.point_arrays.push_back({"contact_force", MatX(r.contact_force), false});
    a.point_arrays.push_back({"friction_force", MatX(r.friction_force), false});
    a.point_arrays.push_back({"constraint_kind", MatX(r.constraint_kind.cast<double>()), true});
    a.cell_arrays.push_back({"von_mises", MatX(r.von_mises.element), false});
    return a;
}

}  // namespace

nlohmann::json simulation_summary(const ParsedScene& parsed, const simulation::SimulationResult& r,
                                  double wall_time_s) {
    return summary_json(parsed, r, wall_time_s);
}

nlohmann::json write_simulation_outputs(const OutputFolder& out, const ParsedScene& parsed,
                                        const simulation::SimulationResult& r, double wall_time_s) {
    std::vector<std::string> written;
    if (r.solve.converged) {
        const std::string name = parsed.mesh_path.empty() ? parsed.scene.mesh_source : parsed.mesh_path.string();
        const mesh::BoundarySurface boundary =
            mesh::extract_closed_boundary(r.solve.positions, parsed.scene.mesh.tets, name);
        mesh::io::write_mesh(out.path("deformed.vtu"), r.solve.positions, parsed.scene.mesh.tets,
                             result_arrays(r));
        const mesh::SurfaceMesh surface = boundary.compact(r.solve.positions);
        mesh::io::write_surface(out.path("surface.stl"), surface);
        // In double precision, each vertex with its node of deformed.vtu (0-based).
        mesh::io::write_surface(out.path("surface.vtu"), surface,
                                {{{"node", MatX(boundary.nodes.cast<double>()), true}}, {}});
        written = {"deformed.vtu", "surface.stl", "surface.vtu"};
    }
    nlohmann::json summary = summary_json(parsed, r, wall_time_s);
    summary["outputs"] = written;
    write_json(out.path("summary.json"), summary);
    return summary;
}

int run_simulate(const SimulateOptions& options) {
    const auto start = std::chrono::steady_clock::now();
    OutputFolder out(options.out, {"deformed.vtu", "surface.stl", "surface.vtu", "summary.json"});
    out.protect(options.scene);
    try {
        std::optional<LengthUnit> unit;
        if (options.length_unit) unit = parse_length_unit(*options.length_unit);
        const ParsedScene parsed = parse_scene(options.scene, unit);
        out.protect(parsed.mesh_path);
        const Logger logger = make_stderr_logger(options.quiet);
        // The outputs need a closed boundary: refused before the solve, not after it. The tets
        // first (the model checks them again), so that tets in mixed node orders are named as
        // that rather than as the mixed orientation of the boundary they give.
        const std::string name = parsed.mesh_path.empty() ? parsed.scene.mesh_source : parsed.mesh_path.string();
        mesh::check_for_simulation(parsed.scene.mesh, name);
        const std::string pinched = mesh::describe_pinched(
            mesh::extract_closed_boundary(parsed.scene.mesh.rest_positions, parsed.scene.mesh.tets, name));
        if (!pinched.empty()) logger.warn("{}: {}", name, pinched);
        out.begin();
        // surface.stl needs the STL module: loaded beside the solve (nothing below uses VTK until
        // the outputs).
        const std::future<void> stl_module = mesh::io::load_stl_obj_module_async();
        const simulation::SimulationResult r = simulation::run_simulation(parsed.scene, logger);
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        stl_module.wait();
        write_simulation_outputs(out, parsed, r, wall);
        if (!r.solve.converged) {
            print_error(fmt::format("{}: {}", options.scene, r.solve.message));
            return kExitNotConverged;
        }
        logger.info("wrote {}/deformed.vtu, surface.stl, surface.vtu, summary.json ({:.3f} s)",
                    out.dir().string(), wall);
        return kExitOk;
    } catch (const std::exception& e) {
        out.clear_after_failure();
        return exit_after_error(e);
    }
}

}  // namespace bcid::app
